// The corrector's operating point (both amplitudes balanced together) and the noise it passes
// on a scenario (pass_through.hpp; docs/theory.md 7 and 7a), against closed forms and against
// the discrete estimator simulated.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <variant>
#include <vector>

#include "decotune/analysis/describing_function.hpp"
#include "decotune/analysis/identification.hpp"
#include "decotune/analysis/pass_through.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/random.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::analysis {
namespace {

const CorrectorParams kPaper{1.0, 30.0, 0.1, 1 / 1.2};

// The balance is what it claims: a1 is the describing-function gain of the velocity term at the
// A_c2 the model itself gives, A_c2 = a0 A_c1 / |j w + a1|.
TEST(CorrectorBalance, VelocityAmplitudeIsTheOneTheModelGives) {
  for (const CorrectorParams& p :
       {kPaper, CorrectorParams{0.5, 2.0, 0.8, 0.9}, CorrectorParams{3.0, 0.2, 0.5, 0.4}}) {
    for (double a : {1e-3, 0.3, 20.0}) {
      for (double w : {0.01, 1.0, 50.0}) {
        const CorrectorBalance b = corrector_balance(p, a, w);
        const SecondOrder& m = b.model;
        EXPECT_NEAR(b.a_c2, m.a0 * a / std::hypot(w, m.a1), 1e-14 * b.a_c2);
        const SecondOrder direct = corrector_quasi_linear(p, a, b.a_c2);
        EXPECT_NEAR(m.a1, direct.a1, 1e-12 * m.a1) << "alpha " << p.alpha_c << " A " << a;
        EXPECT_DOUBLE_EQ(m.a0, direct.a0);
      }
    }
  }
}

// At w = w_c the balance gives zeta = zeta0 (1 + 4 zeta^2)^((1 - alpha)/2), with zeta0 the
// amplitude-free damping of the old convention A_c2 = w_c A_c1:
//   zeta0 = (1/2) k2 Omega(alpha) eps^-3 (k1 Omega(rho) eps^(rho-3))^(alpha/2 - 1),
// since |j w_c + a1| = w_c sqrt(1 + 4 zeta^2). So the damping is amplitude-free too.
TEST(CorrectorBalance, DampingAtTheNaturalFrequencySolvesItsClosedForm) {
  for (double alpha : {0.1, 0.5, 0.9}) {
    const CorrectorParams p{1.3, 3.0, alpha, 0.8};
    const double rho = alpha / (2 - alpha);
    const double zeta0 = 0.5 * p.k2 * omega(alpha) * std::pow(p.eps_c, -3.0) *
                         std::pow(p.k1 * omega(rho) * std::pow(p.eps_c, rho - 3), alpha / 2 - 1);
    for (double a : {1e-4, 0.2, 30.0}) {
      const double z = corrector_at_amplitude(p, a).damping();
      EXPECT_NEAR(z, zeta0 * std::pow(1 + 4 * z * z, (1 - alpha) / 2), 1e-10 * z)
          << "alpha " << alpha << " A " << a;
    }
  }
  // The paper's corrector: zeta0 = 15.5, but balanced, zeta = 4.1e14: xh2 is pinned to y2.
  EXPECT_NEAR(corrector_at_amplitude(kPaper, 1.0).damping(), 4.141e14, 0.001e14);
}

// The semi-implicit corrector follows the balanced model even where it is pinned: the paper's
// y1 -> xh1 gain is 1e-15 (A_c2 = w_c A_c1 said 0.047 rad/s of bandwidth). Measured within 4%
// at Ts = 1 and 10 ms (the describing function's error at alpha_c = 0.1).
TEST(CorrectorBalance, SemiImplicitCorrectorFollowsTheBalancedModelWhenPinned) {
  for (double ts : {0.001, 0.01}) {
    for (double w : {0.5, 5.0}) {
      const SineResponse p = predict_corrector(kPaper, 1.0, w);
      const SineResponse m = identify_corrector(kPaper, 1.0, w, ts, Discretisation::kSemiImplicit,
                                                5, 3);
      EXPECT_LT(std::abs(p.gain), 1e-14);
      EXPECT_NEAR(std::abs(m.gain) / std::abs(p.gain), 1.0, 0.05) << "Ts " << ts << " w " << w;
      EXPECT_NEAR(std::arg(m.gain), std::arg(p.gain), 0.01);
    }
  }
}

// E[x sig(x, a)] / sigma^2 for x ~ N(0, sigma^2), against a quadrature of the expectation.
TEST(RandomInputGain, IsTheStatisticalLinearisation) {
  for (double a : {0.0, 0.05, 0.5, 1.0}) {
    for (double sigma : {0.01, 1.0, 8.0}) {
      const double expectation = integrate_tanh_sinh(
          [&](double x) {
            return 2.0 * x * std::pow(x, a) * std::exp(-0.5 * x * x / (sigma * sigma)) /
                   (std::sqrt(2 * std::numbers::pi) * sigma);
          },
          0.0, 40.0 * sigma, 1e-13);
      EXPECT_NEAR(random_input_gain(a, sigma), expectation / (sigma * sigma),
                  1e-9 * expectation / (sigma * sigma))
          << "a " << a << " sigma " << sigma;
    }
  }
  EXPECT_DOUBLE_EQ(random_input_gain(1.0, 3.0), 1.0);
}

// The density of the step between two draws integrates to 1 with twice the variance.
TEST(DifferenceDensity, IntegratesToOneWithTwiceTheVariance) {
  std::vector<NoiseModel> models;
  models.push_back({NoiseKind::kGaussian, 0.05});
  models.push_back({NoiseKind::kLaplace, 0.05});
  models.push_back({NoiseKind::kUniform, 0.05});
  models.push_back({NoiseKind::kOutlierMixture, 0.02, 0.0, 3.0, 0.1, 0.3});
  models.push_back({NoiseKind::kStudentT, 0.0, 0.04, 5.0});
  for (const NoiseModel& n : models) {
    const double var = n.standard_deviation() * n.standard_deviation();
    double mass = 0.0, second = 0.0;
    const double dx = 2e-3, end = 4.0;
    for (double x = -end; x <= end; x += dx) {
      const double f = difference_density(n, x);
      mass += f * dx;
      second += x * x * f * dx;
    }
    EXPECT_NEAR(mass, 1.0, 1e-3) << to_string(n.kind);
    // The Student-t's (dof 5) fourth-moment-heavy tail beyond 4 m/s holds 0.1% of its variance.
    EXPECT_NEAR(second / (2 * var), 1.0, n.kind == NoiseKind::kStudentT ? 5e-3 : 1e-3)
        << to_string(n.kind);
  }
  EXPECT_EQ(difference_density({}, 0.0), 0.0);
}

// The window's mean square about its mean of a first-order process, against an ensemble of
// exactly discretised Ornstein-Uhlenbeck paths (1000 paths of 1000 steps: the ensemble's relative
// standard error is at most 4.5%, a path's window variance having a relative spread of at most
// sqrt(2), so 15% bounds it), slow, medium and fast against the window, and the random walk.
TEST(WindowMeanSquare, IsTheEnsembleVarianceAboutTheWindowMean) {
  const double q = 2.0, window = 10.0;
  for (double g : {0.0, 0.01, 0.3, 10.0}) {
    Rng rng(7);
    const int paths = 1000, steps = 1000;
    const double dt = window / steps;
    const double phi = std::exp(-g * dt);
    const double innovation =
        g > 0.0 ? std::sqrt(q / (2 * g) * (1 - phi * phi)) : std::sqrt(q * dt);
    double sum = 0.0;
    for (int p = 0; p < paths; ++p) {
      double x = g > 0.0 ? std::sqrt(q / (2 * g)) * rng.normal() : 0.0;  // stationary start
      double s1 = 0.0, s2 = 0.0;
      for (int k = 0; k < steps; ++k) {
        x = phi * x + innovation * rng.normal();
        s1 += x;
        s2 += x * x;
      }
      sum += s2 / steps - (s1 / steps) * (s1 / steps);
    }
    const double expected = window_mean_square(q, g, window);
    EXPECT_NEAR(sum / paths / expected, 1.0, 0.15) << "g " << g;
  }
  EXPECT_DOUBLE_EQ(window_mean_square(q, 0.0, window), q * window / 6);
  EXPECT_DOUBLE_EQ(window_mean_square(q, 0.5, 0.0), q / (2 * 0.5));
  EXPECT_EQ(window_mean_square(0.0, 0.0, window), 0.0);
}

// The spectral form of the window's mean square: a first-order process (spectrum
// 2 s2 g/(g^2 + w^2)) through no filter is the closed form above, to the quadrature's 1e-4;
// white noise of intensity q through g/(s + g) is the same first-order process.
TEST(WindowMeanSquare, SpectralFormAgreesWithTheClosedForm) {
  const double window = 50.0;
  for (double g : {1e-6, 0.02, 1.0, 30.0}) {
    const double s2 = 4.0;
    const double spectral = window_mean_square(
        [&](double w) { return 2.0 * s2 * g / (g * g + w * w); }, [](double) { return 1.0; },
        window);
    const double closed = window_mean_square(2.0 * g * s2, g, window);
    EXPECT_NEAR(spectral / closed, 1.0, 1e-4) << "g " << g;
    const double filtered = window_mean_square(
        [](double) { return 3.0; }, [&](double w) { return g * g / (g * g + w * w); }, window);
    EXPECT_NEAR(filtered / window_mean_square(3.0 * g * g, g, window), 1.0, 1e-4) << "g " << g;
  }
}

// gps-large-error at its nominal values: the predictions below are made at the values the
// scenario's fields hold, so the simulations that measure them run those values too, not each
// seed's draw of its uncertain numbers (as analyze --verify does, docs/theory.md 7b).
DoubleIntegratorScenario gps_large_error() {
  return nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
}

// The GPS noise in xh1 as docs/theory.md 7a measures it: the change of xh1 when the GPS noise is
// switched off (same seed) over the metric window, its RMS about its mean (the noise) and the
// RMS of that mean (the offset the noise left before the window), each a root mean square over
// `seeds` seeds from 1.
struct GpsNoise {
  double fluctuation;
  double offset;
};
GpsNoise measured_gps_noise(const DoubleIntegratorScenario& s, const CorrectorParams& c,
                            double ts, int seeds) {
  EstimatorSet set;
  set.sample_period_s = ts;
  set[s.channel].corrector = c;
  DoubleIntegratorScenario quiet = s;
  quiet.position_sensor.noise = NoiseModel{};
  double fluctuation = 0.0, offset = 0.0;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::vector<double> a, b;
    SimulationOptions o;
    o.seed = static_cast<std::uint64_t>(seed);
    o.trace = [&](const TraceSample& t) {
      if (t.t >= s.settle_after_s) a.push_back(t.xh1);
    };
    simulate(s, set, o);
    o.trace = [&](const TraceSample& t) {
      if (t.t >= s.settle_after_s) b.push_back(t.xh1);
    };
    simulate(quiet, set, o);
    const double n = static_cast<double>(a.size());
    double mean = 0.0, q = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) mean += (a[i] - b[i]) / n;
    for (std::size_t i = 0; i < a.size(); ++i) q += (a[i] - b[i] - mean) * (a[i] - b[i] - mean);
    fluctuation += q / n;
    offset += mean * mean;
  }
  return {std::sqrt(fluctuation / seeds), std::sqrt(offset / seeds)};
}

// The paper's corrector on gps-large-error is pinned: the GPS reaches xh1 only through the share
// of the position term that the velocity term's answer to the radar's steps lets through. That
// share grows like the ninth power of the step (alpha_c = 0.1), so a few large radar steps of a
// run make it, and the pass-through is heavy-tailed: per seed from 1e-7 to 1.1e-5 m at 10 ms.
// The prediction is its expectation; measured over 12 seeds 4.8e-6 m (10 ms) and 1.4e-4 m
// (1 ms) against 4.6e-6 and 2.7e-5 predicted (1.05x and 5.2x). The tolerance is the factor 10
// of docs 7b. The old model predicted 0.103 m.
TEST(PassThrough, PinnedCorrectorGpsNoiseAgainstTwelveSeeds) {
  const DoubleIntegratorScenario s = gps_large_error();
  for (double ts : {0.001, 0.01}) {
    const CorrectorPassThrough p =
        corrector_pass_through(kPaper, Discretisation::kSemiImplicit, ts, rule_context(s), 1.0);
    EXPECT_EQ(p.operating_point.regime, CorrectorRegime::kPinned);
    ASSERT_TRUE(p.position_noise.value);
    const double measured = measured_gps_noise(s, kPaper, ts, 12).fluctuation;
    EXPECT_LT(std::max(*p.position_noise.value / measured, measured / *p.position_noise.value),
              10.0)
        << "Ts " << ts << ": predicted " << *p.position_noise.value << ", measured " << measured;
  }
}

// Without radar noise the same corrector is described by the balanced quasi-linear model, and
// its pull is the continuous one: nothing of the GPS noise varies in xh1 within the window (3e-15
// m). What the pinned corrector keeps is its start, as an offset: from zero, the GPS noise read
// in the few steps while xh2 climbs from 0 to y2 stays in xh1 for good (2.5e-6 m on seed 1,
// 7.8e-4 m on seed 2); started on the measurements, xh1 keeps the first reading's noise (1.6 m
// RMS over seeds 1-2). The noise model has no term for the start.
TEST(PassThrough, WithoutRadarNoiseTheCorrectorIsQuasiLinear) {
  DoubleIntegratorScenario s = gps_large_error();
  s.velocity_sensor.noise = NoiseModel{};
  const CorrectorPassThrough p =
      corrector_pass_through(kPaper, Discretisation::kSemiImplicit, 0.01, rule_context(s), 1.0);
  EXPECT_EQ(p.operating_point.regime, CorrectorRegime::kQuasiLinear);
  EXPECT_LT(*p.position_noise.value, 1e-9);
  EXPECT_EQ(*p.velocity_noise.value, 0.0);
  const GpsNoise from_zero = measured_gps_noise(s, kPaper, 0.01, 2);
  EXPECT_LT(from_zero.fluctuation, 1e-9);
  EXPECT_GT(from_zero.offset, 1e-4);
  s.estimator_start = EstimatorStart::kMeasurement;
  const GpsNoise from_readings = measured_gps_noise(s, kPaper, 0.01, 2);
  EXPECT_LT(from_readings.fluctuation, 1e-9);
  EXPECT_GT(from_readings.offset, 0.5);
}

// A corrector that is quasi-linear on the scenario (alpha_c = 0.8, zeta 2.5): the GPS noise
// through a0/(s^2 + a1 s + a0) at the balanced amplitudes over the window, 0.131 m, against
// 0.227 m measured on seeds 1-8 (the describing function at alpha_c = 0.8 passes 0.58 of it):
// within a factor 2 on seeds 1-3.
TEST(PassThrough, QuasiLinearCorrectorGpsNoiseAgainstSimulation) {
  const DoubleIntegratorScenario s = gps_large_error();
  const CorrectorParams c{0.5, 2.0, 0.8, 0.9};
  const CorrectorPassThrough p =
      corrector_pass_through(c, Discretisation::kSemiImplicit, 0.01, rule_context(s), 1.0);
  EXPECT_EQ(p.operating_point.regime, CorrectorRegime::kQuasiLinear);
  const double measured = measured_gps_noise(s, c, 0.01, 3).fluctuation;
  const double ratio = *p.position_noise.value / measured;
  EXPECT_GT(ratio, 0.5) << measured;
  EXPECT_LT(ratio, 2.0) << measured;
}

}  // namespace
}  // namespace decotune::analysis
