// Noise models, signals and the measurement-error process: moments and bounds that follow
// from their definitions, with tolerances of several standard errors of the estimate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <vector>

#include "decotune/engine/noise.hpp"
#include "decotune/engine/random.hpp"
#include "decotune/engine/sensors.hpp"
#include "decotune/engine/signals.hpp"

namespace decotune {
namespace {

struct Moments {
  double mean, std, kurtosis;
};

Moments moments_of(const NoiseModel& m, int n, std::uint64_t seed) {
  Rng rng(seed);
  double s1 = 0, s2 = 0, s4 = 0;
  std::vector<double> x(static_cast<std::size_t>(n));
  for (auto& v : x) {
    v = sample(m, rng);
    s1 += v;
  }
  const double mean = s1 / n;
  for (double v : x) {
    const double d = (v - mean) * (v - mean);
    s2 += d;
    s4 += d * d;
  }
  const double var = s2 / n;
  return {mean, std::sqrt(var), s4 / n / (var * var)};
}

struct NoiseCase {
  NoiseModel model;
  double kurtosis;  // of the distribution (Gaussian 3, Laplace 6, uniform 1.8, t_nu 3 + 6/(nu-4))
};

class NoiseMoments : public ::testing::TestWithParam<NoiseCase> {};

// n = 400000 draws: the relative standard error of the sample std is sqrt((kurtosis - 1)/(4n)),
// at most 0.3% for these models; 2% is more than six standard errors.
TEST_P(NoiseMoments, HaveTheModelsMeanStdAndKurtosis) {
  const auto& [model, kurtosis] = GetParam();
  const Moments m = moments_of(model, 400000, 11);
  const double std = model.standard_deviation();
  EXPECT_NEAR(m.mean, 0.0, 5 * std / std::sqrt(400000.0));
  EXPECT_NEAR(m.std, std, 0.02 * std) << to_string(model.kind);
  EXPECT_NEAR(m.kurtosis, kurtosis, 0.1 * kurtosis) << to_string(model.kind);
}

INSTANTIATE_TEST_SUITE_P(
    AllKinds, NoiseMoments,
    ::testing::Values(NoiseCase{{NoiseKind::kGaussian, 0.7}, 3.0},
                      NoiseCase{{NoiseKind::kLaplace, 0.7}, 6.0},
                      NoiseCase{{NoiseKind::kUniform, 0.7}, 1.8},
                      NoiseCase{{.kind = NoiseKind::kStudentT, .scale = 0.5, .dof = 10.0}, 4.0},
                      // mixture: 5% outliers of 10x the std; kurtosis
                      // 3 (0.95 + 0.05 * 10^4) / (0.95 + 0.05 * 10^2)^2
                      NoiseCase{{.kind = NoiseKind::kOutlierMixture,
                                 .std = 0.1,
                                 .outlier_probability = 0.05,
                                 .outlier_std = 1.0},
                                3 * (0.95 + 0.05 * 1e4) / ((0.95 + 5) * (0.95 + 5))}),
    [](const ::testing::TestParamInfo<NoiseCase>& param_info) {
      std::string name(to_string(param_info.param.model.kind));
      std::erase(name, '-');
      return name;
    });

TEST(Noise, StudentTHasHeavyTailsAtLowDof) {
  // P(|T_3| > 10) = 2.14e-3 (t distribution CDF); 200000 draws give 428 +- 21.
  const NoiseModel m{.kind = NoiseKind::kStudentT, .scale = 1.0, .dof = 3.0};
  Rng rng(5);
  int tail = 0;
  for (int i = 0; i < 200000; ++i) tail += std::fabs(sample(m, rng)) > 10.0;
  EXPECT_NEAR(tail, 428, 5 * 21);
}

TEST(Random, StreamsAreIndependentOfEachOtherAndReproducible) {
  Rng a(1, Stream::kPositionNoise), b(1, Stream::kPositionNoise), c(1, Stream::kVelocityNoise),
      d(2, Stream::kPositionNoise);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
    EXPECT_NE(x, d.next());
  }
}

TEST(Signals, DeterministicComponentsEvaluateExactly) {
  using K = SignalComponent::Kind;
  const SignalSpec spec{
      {{.kind = K::kConstant, .value = 0.5},
       {.kind = K::kSine, .amplitude = 2.0, .frequency_hz = 0.25, .phase_rad = 0.1},
       {.kind = K::kStep, .value = -1.0, .time_s = 3.0},
       {.kind = K::kRamp, .start_s = 1.0, .end_s = 2.0, .slope = 4.0}}};
  const Signal s(spec, Rng(0));
  for (double t : {0.0, 0.5, 1.5, 2.5, 3.0, 10.0}) {
    const double ramp = t <= 1.0 ? 0.0 : 4.0 * (std::min(t, 2.0) - 1.0);
    const double expected = 0.5 + 2.0 * std::sin(2 * std::numbers::pi * 0.25 * t + 0.1) +
                            (t >= 3.0 ? -1.0 : 0.0) + ramp;
    EXPECT_NEAR(s(t), expected, 1e-14) << "t = " << t;
  }
}

// Band-limited random: its RMS over a long window is the spec's, and its derivative never
// exceeds derivative_bound() (Assumption 3.1's L_sigma).
TEST(Signals, RandomComponentHasItsRmsAndABoundedDerivative) {
  const SignalSpec spec{
      {{.kind = SignalComponent::Kind::kRandom, .rms = 0.3, .bandwidth_hz = 0.5, .count = 32}}};
  const Signal s(spec, Rng(21));
  double sum_sq = 0, max_slope = 0;
  const double dt = 0.04;
  const int n = 100000;  // 4000 s: many periods of the slowest sines
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    sum_sq += s(t) * s(t);
    max_slope = std::max(max_slope, std::fabs(s(t + 1e-6) - s(t - 1e-6)) / 2e-6);
  }
  // The RMS of a finite sum of sines over a finite window: frequencies near 0 converge slowly,
  // so allow 10%.
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.3, 0.03);
  EXPECT_LE(max_slope, s.derivative_bound());
  EXPECT_LE(s.derivative_bound(), 0.3 * std::sqrt(2.0 * 32) * 2 * std::numbers::pi * 0.5 + 1e-12);
}

// value_bound is the supremum of |signal(t)|: attained by a single term (a sine at its crest, a
// ramp held at its end, a step after its jump), never exceeded by a sum, and approached by a sum
// of sines of incommensurate frequencies over a long run, as their phases come near alignment.
TEST(Signals, ValueBoundIsTheSupremumOfTheSignal) {
  using K = SignalComponent::Kind;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Single terms: the bound in closed form, and the signal reaching it.
  const SignalSpec sine{{{.kind = K::kSine, .amplitude = -2.0, .frequency_hz = 0.25}}};
  EXPECT_EQ(value_bound(sine), 2.0);
  const Signal s(sine, Rng(0));
  EXPECT_NEAR(std::fabs(s(1.0)), 2.0, 1e-15) << "the crest at t = 1/(4 f)";
  const SignalSpec ramp{{{.kind = K::kRamp, .start_s = 1.0, .end_s = 3.5, .slope = -0.4}}};
  EXPECT_NEAR(value_bound(ramp), 1.0, 1e-15);
  EXPECT_NEAR(std::fabs(Signal(ramp, Rng(0))(100.0)), 1.0, 1e-15) << "held at its end value";
  const SignalSpec backwards{{{.kind = K::kRamp, .start_s = 2.0, .end_s = 1.0, .slope = 3.0}}};
  EXPECT_EQ(value_bound(backwards), 3.0);
  EXPECT_EQ(std::fabs(Signal(backwards, Rng(0))(5.0)), 3.0) << "an end before the start holds";
  EXPECT_EQ(value_bound({{{.kind = K::kRamp, .end_s = kInf, .slope = 0.1}}}), kInf);
  EXPECT_EQ(value_bound({{{.kind = K::kRamp, .end_s = kInf, .slope = 0.0}}}), 0.0);
  EXPECT_EQ(value_bound({{{.kind = K::kStep, .value = -0.7, .time_s = 2.0}}}), 0.7);
  EXPECT_EQ(value_bound({{{.kind = K::kConstant, .value = -0.3}}}), 0.3);
  EXPECT_EQ(value_bound({}), 0.0);
  // A random term is `count` sines of amplitude rms sqrt(2 / count): rms sqrt(2 count) in all.
  EXPECT_NEAR(value_bound({{{.kind = K::kRandom, .rms = 0.05, .bandwidth_hz = 0.5, .count = 16}}}),
              0.05 * std::sqrt(32.0), 1e-15);

  // A sum: a constant, two sines at f and sqrt(2) f, a random term of two sines; bound
  // 0.1 + 0.5 + 0.3 + 2 * 0.2 = 1.3.
  const SignalSpec sum{
      {{.kind = K::kConstant, .value = 0.1},
       {.kind = K::kSine, .amplitude = 0.5, .frequency_hz = 0.1},
       {.kind = K::kSine, .amplitude = 0.3, .frequency_hz = 0.1 * std::numbers::sqrt2},
       {.kind = K::kRandom, .rms = 0.2, .bandwidth_hz = 0.3, .count = 2}}};
  const double bound = value_bound(sum);
  EXPECT_NEAR(bound, 1.3, 1e-12);
  // 2e5 s sampled every 0.02 s (frequencies <= 0.3 Hz: a crest is missed by at most
  // (2 pi 0.3 0.01)^2 / 2 = 2e-4 of its amplitude). Measured peaks: 0.9997, 0.9950, 0.9992 of the
  // bound for seeds 1-3 (0.980, 0.924, 0.980 after 2000 s: the alignment takes long).
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Signal x(sum, Rng(seed));
    double peak = 0.0;
    for (int i = 0; i < 10'000'000; ++i) peak = std::max(peak, std::fabs(x(i * 0.02)));
    EXPECT_LE(peak, bound) << "seed " << seed;
    EXPECT_GT(peak, 0.98 * bound) << "seed " << seed;
  }
}

TEST(MeasurementError, IsClampedToItsBound) {
  using K = ErrorComponent::Kind;
  const MeasurementErrorSpec spec{5.0,
                                  {{.kind = K::kDrift, .rate_per_s = 1.0},
                                   {.kind = K::kGaussMarkov, .std = 3.0, .tau_s = 10.0}}};
  MeasurementError d(spec, Rng(3));
  for (double t = 0; t < 100; t += 0.2) {
    const double v = d(t);
    EXPECT_LE(std::fabs(v), 5.0);
  }
  EXPECT_EQ(d(100.0), 5.0) << "the drift has long exceeded the bound";
}

// Gauss-Markov propagated exactly: stationary std, and lag correlation exp(-dt/tau).
TEST(MeasurementError, GaussMarkovHasItsStdAndCorrelationTime) {
  using K = ErrorComponent::Kind;
  const double tau = 2.0, dt = 0.5, std = 4.0;
  MeasurementError d({1e9, {{.kind = K::kGaussMarkov, .std = std, .tau_s = tau}}}, Rng(8));
  const int n = 200000;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = d(i * dt);
  double s2 = 0, s11 = 0;
  for (int i = 0; i < n; ++i) s2 += x[i] * x[i];
  for (int i = 1; i < n; ++i) s11 += x[i] * x[i - 1];
  EXPECT_NEAR(std::sqrt(s2 / n), std, 0.03 * std);
  EXPECT_NEAR(s11 / s2, std::exp(-dt / tau), 0.02);
}

TEST(MeasurementError, JumpsAreBoundedPiecewiseConstantLevels) {
  using K = ErrorComponent::Kind;
  MeasurementError d({100.0, {{.kind = K::kJumps, .amplitude = 8.0, .rate_hz = 0.1}}}, Rng(4));
  int changes = 0;
  double last = d(0.0);
  for (double t = 0.1; t < 1000.0; t += 0.1) {
    const double v = d(t);
    EXPECT_LE(std::fabs(v), 8.0);
    changes += v != last;
    last = v;
  }
  // A Poisson process of rate 0.1/s over 1000 s: 100 +- 10 jumps.
  EXPECT_NEAR(changes, 100, 40);
}

// Regression (review of the foundation work): a huge jump rate looped for ever once the
// exponential increments fell below one ulp of the jump time.
TEST(MeasurementError, HugeJumpRatesCostOneDrawPerQuery) {
  using K = ErrorComponent::Kind;
  MeasurementError d({10.0, {{.kind = K::kJumps, .amplitude = 8.0, .rate_hz = 1e300}}}, Rng(4));
  for (double t = 0.0; t < 1000.0; t += 0.5) EXPECT_LE(std::fabs(d(t)), 8.0);
}

TEST(Sensor, AddsBiasAndHoldsReadingsInOutages) {
  const SensorSpec spec{
      .rate_hz = 10.0, .bias = 0.25, .dropout = {.probability = 0.3, .mean_duration_s = 0.5}};
  SampledSensor s(spec, Rng(1), Rng(2));
  EXPECT_EQ(s.sample(0.0, 1.0), 1.25) << "the first sample is always valid";
  int dropped = 0;
  double previous = s.reading();
  for (int i = 1; i <= 1000; ++i) {
    const double t = 0.1 * i;
    const double reading = s.sample(t, t);  // the true value changes at every sample
    if (s.in_dropout()) {
      ++dropped;
      EXPECT_EQ(reading, previous) << "an outage must hold the last valid reading";
    } else {
      EXPECT_EQ(reading, t + 0.25);
    }
    previous = reading;
  }
  // Outages start with p = 0.3 per valid sample and last 5 samples on average:
  // the fraction dropped is about 0.3 * 5 / (1 + 0.3 * 5) = 0.6.
  EXPECT_GT(dropped, 450);
  EXPECT_LT(dropped, 750);
}

}  // namespace
}  // namespace decotune
