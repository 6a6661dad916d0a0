#include "decotune/analysis/verification.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/identification.hpp"
#include "decotune/analysis/pass_through.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"

namespace decotune::analysis {

namespace {

using cd = std::complex<double>;

std::string num(double v) {
  char b[32];
  decotune::c_snprintf(b, sizeof b, "%.4g", v);
  return b;
}

// The tolerances of docs/theory.md 7b, with the reason for each there.
constexpr double kGpsNoiseFactor = 10.0;   // heavy-tailed: a few radar steps make the pull
constexpr double kLargeErrorFactor = 3.0;  // the radar bursts part is heavy-tailed too (7b)
constexpr double kRadarNoiseFactor = 3.0;  // a random walk over a few seeds; the DF at alpha_c 0.5
constexpr double kObserverNoiseFactor = 1.25;
constexpr double kGainFactor = 1.25;  // describing functions at alpha_c >= 0.05
constexpr double kPhaseDegrees = 10.0;
constexpr double kModeFactor = 1.15;
constexpr double kBandFactor = 1.2;  // the position term moves the orbit: Euler 1-3%, RK4 to 18%

void settle(VerifiedQuantity& q, bool absolute = false) {
  if (!q.predicted || !q.measured) return;
  const double p = *q.predicted, m = *q.measured;
  if (absolute) {
    q.agrees = std::fabs(p - m) <= q.tolerance;
  } else if (std::fabs(p) <= q.floor || std::fabs(m) <= q.floor) {
    q.agrees = std::fabs(p) <= q.floor && std::fabs(m) <= q.floor;
  } else {
    q.agrees = std::max(p / m, m / p) <= q.tolerance && p * m > 0.0;
  }
}

// xh1 and xh4 over the scenario's metric window, one run.
struct Run {
  std::vector<double> xh1, xh4;
  bool completed{true};
  std::string message;
};

Run run(const DoubleIntegratorScenario& s, const EstimatorSet& set, std::uint64_t seed) {
  Run r;
  SimulationOptions o;
  o.seed = seed;
  o.trace = [&](const TraceSample& t) {
    if (t.t < s.settle_after_s) return;
    r.xh1.push_back(t.xh1);
    r.xh4.push_back(t.xh4);
  };
  const SimulationResult result = simulate(s, set, o);
  r.completed = result.status == SimulationStatus::kCompleted;
  r.message = result.message;
  return r;
}

// Mean square of a - b about its mean: the noise's share that varies within the window.
double mean_square_difference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return std::nan("");
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += a[i] - b[i];
  mean /= static_cast<double>(n);
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += (a[i] - b[i] - mean) * (a[i] - b[i] - mean);
  return s / static_cast<double>(n);
}

// The noise passed from each sensor: RMS over the seeds of the change when its noise is off.
struct MeasuredNoise {
  std::optional<double> position_in_xh1, velocity_in_xh1, velocity_in_xh4;
  std::optional<double> error_in_xh1, error_in_xh4;  ///< the large error d
  std::string note;
};

MeasuredNoise measure_noise(const DoubleIntegratorScenario& s, const EstimatorSet& set,
                            const VerifyOptions& opt) {
  DoubleIntegratorScenario no_n1 = s, no_n2 = s, no_d = s;
  no_n1.position_sensor.noise = NoiseModel{};
  no_n2.velocity_sensor.noise = NoiseModel{};
  no_d.measurement_error.components.clear();
  double p1 = 0.0, v1 = 0.0, v4 = 0.0, d1 = 0.0, d4 = 0.0;
  MeasuredNoise m;
  for (int k = 0; k < opt.seeds; ++k) {
    const std::uint64_t seed = opt.first_seed + static_cast<std::uint64_t>(k);
    const Run base = run(s, set, seed), a = run(no_n1, set, seed), b = run(no_n2, set, seed),
              c = run(no_d, set, seed);
    for (const Run* r : {&base, &a, &b, &c}) {
      if (!r->completed) {
        m.note = "the run of seed " + std::to_string(seed) + " did not complete: " + r->message;
        return m;
      }
    }
    p1 += mean_square_difference(base.xh1, a.xh1);
    v1 += mean_square_difference(base.xh1, b.xh1);
    v4 += mean_square_difference(base.xh4, b.xh4);
    d1 += mean_square_difference(base.xh1, c.xh1);
    d4 += mean_square_difference(base.xh4, c.xh4);
  }
  const double n = opt.seeds;
  m.position_in_xh1 = std::sqrt(p1 / n);
  m.velocity_in_xh1 = std::sqrt(v1 / n);
  m.velocity_in_xh4 = std::sqrt(v4 / n);
  m.error_in_xh1 = std::sqrt(d1 / n);
  m.error_in_xh4 = std::sqrt(d4 / n);
  m.note = "RMS about its mean over t >= " + num(s.settle_after_s) +
           " s of the change with that noise (or the large error d) off, " +
           std::to_string(opt.seeds) + " seeds from " + std::to_string(opt.first_seed) + " of '" +
           s.name + "'";
  return m;
}

// Frequencies a sine test can reach in a bounded run: between 2 pi / 60 s and a tenth of the
// Nyquist frequency.
double reachable(double w, double ts) {
  return std::clamp(w, 2.0 * std::numbers::pi / 60.0, 0.1 * std::numbers::pi / ts);
}

void add_gain(std::vector<VerifiedQuantity>& out, const std::string& id, double w,
              std::optional<cd> predicted, cd measured, const std::string& model,
              const std::string& measurement) {
  VerifiedQuantity g{id + "_gain@" + num(w), "1",         std::nullopt,
                     std::abs(measured),     kGainFactor, 0.0,
                     std::nullopt,           model,       measurement};
  VerifiedQuantity ph{id + "_phase_deg@" + num(w),
                      "deg",
                      std::nullopt,
                      std::arg(measured) * 180.0 / std::numbers::pi,
                      kPhaseDegrees,
                      0.0,
                      std::nullopt,
                      model,
                      measurement};
  if (predicted) {
    g.predicted = std::abs(*predicted);
    ph.predicted = std::arg(*predicted) * 180.0 / std::numbers::pi;
  }
  settle(g);
  settle(ph, true);
  out.push_back(std::move(g));
  out.push_back(std::move(ph));
}

// sigma -> xh4 of the discrete observer at w: y2 is the integral of sigma = A_s sin(w t), so
// sigma -> xh4 = (y2 -> xh4) / (j w); the y2 amplitude gives the design error amplitude A_o.
cd observer_sigma_gain(const ObserverParams& o, double a_o, double w, double ts,
                       Discretisation scheme, double* y2_amplitude) {
  const SecondOrder m = observer_quasi_linear(o, a_o);
  const cd s(0.0, w);
  const double a_y = a_o / std::abs(s * s / (s * s + m.a1 * s + m.a0));
  *y2_amplitude = a_y;
  return identify_observer(o, a_y, w, ts, scheme, 20, 5).gain / s;
}

// The -90 degree crossing of `gain(w)` (bisection in log w over w_n/3 .. 3 w_n, 14 halvings) and
// the gain there, as the estimator's measured natural frequency and damping, beside the model's.
template <class Gain>
void add_mode(std::vector<VerifiedQuantity>& out, const std::string& estimator,
              const SecondOrder& model, double ts, const std::string& wn_model,
              const std::string& path, Gain gain) {
  VerifiedQuantity wn{estimator + ".omega_n", "rad/s",     model.natural_frequency(),
                      std::nullopt,           kModeFactor, 0.0,
                      std::nullopt,           wn_model,    ""};
  VerifiedQuantity zeta{estimator + ".zeta",
                        "1",
                        model.damping(),
                        std::nullopt,
                        kModeFactor,
                        0.0,
                        std::nullopt,
                        "the quasi-linear " + estimator + "'s damping",
                        ""};
  const double target = -0.5 * std::numbers::pi;
  double lo = reachable(model.natural_frequency() / 3.0, ts);
  double hi = reachable(model.natural_frequency() * 3.0, ts);
  if (std::arg(gain(lo)) > target && std::arg(gain(hi)) < target) {
    for (int i = 0; i < 14; ++i) {
      const double mid = std::sqrt(lo * hi);
      (std::arg(gain(mid)) > target ? lo : hi) = mid;
    }
    const double w = std::sqrt(lo * hi);
    wn.measured = w;
    zeta.measured = 1.0 / (2.0 * std::abs(gain(w)));
    wn.measurement = zeta.measurement =
        "the -90 degree crossing of " + path + " and its gain there";
  } else {
    wn.measurement = zeta.measurement =
        "no -90 degree crossing of " + path + " between w_n/3 and 3 w_n";
  }
  settle(wn);
  settle(zeta);
  out.push_back(std::move(wn));
  out.push_back(std::move(zeta));
}

}  // namespace

Verification verify_channel(const ChannelEstimators& e, Channel channel, Discretisation scheme,
                            double ts, const DesignTolerances& tol,
                            const DoubleIntegratorScenario& scenario, const VerifyOptions& opt) {
  if (!(e.corrector.k1 > 0 && e.corrector.k2 > 0 && e.observer.k3 > 0 && e.observer.k4 > 0)) {
    throw std::domain_error("verification: the quasi-linear models need k1, k2, k3, k4 > 0");
  }
  if (opt.seeds < 1) throw std::invalid_argument("verification: seeds must be >= 1");
  Verification v;
  // The analysis predicts at the scenario's nominal values (what `check` and `analyze` read), so
  // the runs that measure its predictions are of the nominal scenario too: every uncertain
  // number at its nominal value, none drawn per seed.
  const DoubleIntegratorScenario at_nominal = nominal(scenario);
  const RuleContext ctx = rule_context(at_nominal);
  const bool implicit = scheme == Discretisation::kSemiImplicit;
  const std::string explicit_why =
      "no prediction: the " + std::string(decotune::to_string(scheme)) +
      " corrector's discrete orbits at Ts (docs/theory.md 4) are not in the model";

  // Noise on the nominal scenario.
  EstimatorSet set;
  set.discretisation = scheme;
  set.sample_period_s = ts;
  set[scenario.channel] = e;
  MeasuredNoise noise = measure_noise(at_nominal, set, opt);
  if (!scenario.uncertain.empty() && noise.position_in_xh1) {
    noise.note += ", every uncertain number at its nominal value";
  }
  const CorrectorPassThrough cp =
      corrector_pass_through(e.corrector, scheme, ts, ctx, tol.corrector_amplitude);
  const Prediction op = observer_pass_through(e.observer, ts, ctx, tol.observer_amplitude);
  {
    // The corrector's: predicted only where its step is a contraction (semi-implicit).
    auto corrector_noise = [&](const char* id, std::optional<double> measured, double factor,
                               const Prediction& p) {
      VerifiedQuantity q{id,        "m",   std::nullopt, measured,
                         factor,    1e-12, std::nullopt, implicit ? p.model : explicit_why,
                         noise.note};
      if (implicit) q.predicted = p.value;
      settle(q);
      v.quantities.push_back(std::move(q));
    };
    corrector_noise("corrector.position_noise_rms", noise.position_in_xh1, kGpsNoiseFactor,
                    cp.position_noise);
    corrector_noise("corrector.velocity_noise_rms", noise.velocity_in_xh1, kRadarNoiseFactor,
                    cp.velocity_noise);
    corrector_noise("corrector.large_error_rms", noise.error_in_xh1, kLargeErrorFactor,
                    cp.large_error);
    // The observer reads no position: the GPS reaches it not at all (the paper's decoupling).
    VerifiedQuantity decoupled{"observer.large_error_rms",
                               "m/s^2",
                               0.0,
                               noise.error_in_xh4,
                               1.0,
                               1e-12,
                               std::nullopt,
                               "eq. (14) has no y1: the observer is decoupled from the GPS",
                               noise.note};
    settle(decoupled);
    v.quantities.push_back(std::move(decoupled));
    VerifiedQuantity o{"observer.velocity_noise_rms",
                       "m/s^2",
                       op.value,
                       noise.velocity_in_xh4,
                       kObserverNoiseFactor,
                       1e-12,
                       std::nullopt,
                       op.model,
                       noise.note};
    settle(o);
    v.quantities.push_back(o);
  }

  // The corrector's y1 -> xh1 (y2 = 0, no noise) about its natural frequency at the design
  // amplitude, at the scheme and Ts.
  const double a_c = tol.corrector_amplitude;
  const double w_c = corrector_at_amplitude(e.corrector, a_c).natural_frequency();
  for (double f : {0.5, 1.0, 2.0}) {
    const double w = reachable(f * w_c, ts);
    const SineResponse m = identify_corrector(e.corrector, a_c, w, ts, scheme, 5, 3);
    std::optional<cd> p;
    if (implicit) p = predict_corrector(e.corrector, a_c, w).gain;
    add_gain(v.quantities, "corrector.y1_xh1", w, p, m.gain,
             implicit ? "quasi-linear, both amplitudes balanced (harmonic balance)" : explicit_why,
             "y1 = " + num(a_c) + " sin(w t), y2 = 0: fundamental of xh1 over 3 periods after 5");
  }

  // The observer's sigma -> xh4 at the design amplitude A_o about w_o.
  const SecondOrder om = observer_quasi_linear(e.observer, tol.observer_amplitude);
  for (double f : {0.5, 1.0, 2.0}) {
    const double w = reachable(f * om.natural_frequency(), ts);
    double a_y = 0.0;
    const cd m = observer_sigma_gain(e.observer, tol.observer_amplitude, w, ts, scheme, &a_y);
    const cd s(0.0, w);
    const cd p = predict_observer(e.observer, a_y, w).gain / s;
    add_gain(v.quantities, "observer.sigma_xh4", w, p, m,
             "quasi-linear at the balanced A_o (harmonic balance)",
             "y2 = " + num(a_y) + " sin(w t) (sigma its derivative), h = 0: fundamental of xh4");
  }

  // Natural frequency and damping where an estimator oscillates (zeta < 1): both low-passes,
  // a0/(s^2 + a1 s + a0) (y1 -> xh1) and b0/(s^2 + b1 s + b0) (sigma -> xh4), have phase -90
  // degrees at w_n and gain 1/(2 zeta) there. The corrector's only where its step contracts.
  if (implicit) {
    const SecondOrder cm = corrector_at_amplitude(e.corrector, a_c);
    if (cm.damping() < 1.0) {
      // y1 = A sin(w t) leaves e1 = |s (s + a1) / D| A, sqrt(1 + 1/(4 zeta^2)) A at w_n.
      const double a_y = a_c / std::sqrt(1.0 + 1.0 / (4.0 * cm.damping() * cm.damping()));
      add_mode(
          v.quantities, "corrector", cm, ts, "eq. (18) at A_c1 = " + num(a_c),
          "y1 -> xh1 of the discrete corrector (y1 = " + num(a_y) + " sin(w t), y2 = 0)",
          [&](double w) { return identify_corrector(e.corrector, a_y, w, ts, scheme, 5, 3).gain; });
    }
  }
  if (om.damping() < 1.0) {
    add_mode(v.quantities, "observer", om, ts, "eq. (19) at A_o = " + num(tol.observer_amplitude),
             "sigma -> xh4 of the discrete observer", [&](double w) {
               double a_y = 0.0;
               return observer_sigma_gain(e.observer, tol.observer_amplitude, w, ts, scheme, &a_y);
             });
  }

  // Chatter bands at rest.
  const ChatterBand band = corrector_chatter(e.corrector, scheme, ts);
  const double observer_band = observer_chatter(e.observer, scheme, ts);
  {
    // Below a thousandth of chatter_max a band counts as none (the continuous corrector's own
    // slow pull leaves up to 5e-5 m/s at alpha_c = 0.9).
    const double floor = 1e-3 * tol.chatter_max;
    VerifiedQuantity q{"corrector.chatter_band",
                       "m/s",
                       std::nullopt,
                       band.simulated,
                       kBandFactor,
                       floor,
                       std::nullopt,
                       "",
                       "the discrete corrector at rest, settled: 2 max|xh2 - y2|"};
    if (band.orbit_band) {
      q.predicted = *band.orbit_band;
      q.model = std::string("the largest attracting orbit of the tau map: ") +
                (band.orbit_false_equilibrium ? "a false equilibrium"
                                              : "period " + std::to_string(band.orbit_period)) +
                " (docs/theory.md 4.1)";
    } else {
      q.predicted = 0.0;
      q.model = "no attracting orbit of the tau map (docs/theory.md 4.1)";
    }
    settle(q);
    v.quantities.push_back(q);
    VerifiedQuantity o{"observer.chatter_band",
                       "m/s",
                       std::nullopt,
                       observer_band,
                       kBandFactor,
                       floor,
                       std::nullopt,
                       "",
                       "the discrete observer at rest, settled"};
    if (implicit) {
      o.predicted = 0.0;
      o.model = "semi-implicit: a contraction, no orbit (docs/theory.md 4.2)";
    } else {
      o.model =
          "no prediction: the quasi-linear boundary gives the order of the band only "
          "(docs/theory.md 4.4)";
    }
    settle(o);
    v.quantities.push_back(o);
  }

  // The rules, with measured values where the predictions do not hold, from the figures measured
  // and predicted above (none computed twice).
  const DiscreteFigures figures{&band, observer_band,
                                observer_quasi_linear_boundary(e.observer, scheme, ts), &cp, &op};
  v.rules = check_channel(e, channel, scheme, ts, tol, ctx, &figures);
  auto replace = [&](const char* rule_id, const VerifiedQuantity& q) {
    if (!q.measured || q.agrees.value_or(false)) return;
    for (Rule& r : v.rules) {
      if (r.id != rule_id) continue;
      use_measured(r, *q.measured,
                   q.predicted ? "the prediction " + num(*q.predicted) + " is off by more than " +
                                     num(q.tolerance) + "x; " + q.measurement
                               : q.measurement);
    }
  };
  for (const VerifiedQuantity& q : v.quantities) {
    if (q.id == "corrector.position_noise_rms") replace("corrector.filtering", q);
    if (q.id == "observer.velocity_noise_rms") replace("observer.filtering", q);
  }
  return v;
}

}  // namespace decotune::analysis
