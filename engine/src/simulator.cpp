#include "decotune/engine/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "substeps.hpp"
#include "validation.hpp"

namespace decotune {

namespace {

using detail::fail;
using detail::positive_finite;
using detail::valid_measurement_error;
using detail::valid_sensor;
using detail::valid_signals;

// The double integrator's right-hand side depends on x2 and u(t) = h(t) + sigma(t) only, so an
// RK4 step needs u at t, t + hs/2 and t + hs.
struct PlantState {
  double x1, x2;
};

inline void rk4_plant_step(PlantState& x, double u0, double u_mid, double u1, double hs) {
  const double v1 = x.x2;
  const double v2 = x.x2 + 0.5 * hs * u0;
  const double v3 = x.x2 + 0.5 * hs * u_mid;
  const double v4 = x.x2 + hs * u_mid;
  x.x1 += hs / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  x.x2 += hs / 6.0 * (u0 + 4.0 * u_mid + u1);
}

}  // namespace

bool is_valid(const DoubleIntegratorScenario& s, std::string* why) {
  if (!positive_finite(s.duration_s)) return fail(why, "duration_s must be a finite number > 0");
  if (!positive_finite(s.plant_step_s))
    return fail(why, "plant_step_s must be a finite number > 0");
  if (!std::isfinite(s.settle_after_s) || s.settle_after_s < 0.0) {
    return fail(why, "settle_after_s must be a finite number >= 0");
  }
  if (!std::isfinite(s.position_tolerance_m) || s.position_tolerance_m < 0.0 ||
      !std::isfinite(s.uncertainty_tolerance) || s.uncertainty_tolerance < 0.0) {
    return fail(why, "the settling tolerances must be finite numbers >= 0");
  }
  if (!std::isfinite(s.x1_initial_m) || !std::isfinite(s.x2_initial_m_per_s)) {
    return fail(why, "the initial state must be finite");
  }
  if (!valid_measurement_error(s.measurement_error, "measurement_error", why)) return false;
  if (!valid_signals({&s.known_input, &s.uncertainty}, "known_input and uncertainty", why)) {
    return false;
  }
  if (s.baseline && !s.baseline->is_valid(why)) return false;
  if (!uncertain_is_valid(s, why)) return false;
  return valid_sensor(s.position_sensor, "position_sensor", why) &&
         valid_sensor(s.velocity_sensor, "velocity_sensor", why);
}

double simulation_events(const DoubleIntegratorScenario& s, double sample_period_s,
                         double duration_s) {
  return duration_s * (1.0 / s.plant_step_s + s.position_sensor.rate_hz +
                       s.velocity_sensor.rate_hz + 1.0 / sample_period_s);
}

SimulationResult simulate(const DoubleIntegratorScenario& scenario, const EstimatorSet& set,
                          const SimulationOptions& options) {
  std::string why;
  if (!is_valid(scenario, &why)) throw std::invalid_argument("scenario: " + why);
  // A run with uncertain numbers simulates its own draw of them.
  if (!scenario.uncertain.empty()) return simulate(drawn(scenario, options.seed), set, options);
  if (!positive_finite(set.sample_period_s)) {
    throw std::invalid_argument("estimators: sample_period_s must be a finite number > 0");
  }
  const double duration = detail::checked_duration(
      options.duration_s.value_or(scenario.duration_s),
      simulation_events(scenario, set.sample_period_s, 1.0), options.trace_decimation);

  const ChannelEstimators& params = set[scenario.channel];
  const SignalCorrector corrector(params.corrector);
  const UncertaintyObserver observer(params.observer);
  const Discretisation method = set.discretisation;
  const double ts = set.sample_period_s;

  const std::uint64_t seed = options.seed;
  const Signal known_input(scenario.known_input, Rng(seed, Stream::kKnownInput));
  const Signal uncertainty(scenario.uncertainty, Rng(seed, Stream::kUncertainty));
  MeasurementError large_error(scenario.measurement_error, Rng(seed, Stream::kMeasurementError));
  SampledSensor position_sensor(scenario.position_sensor, Rng(seed, Stream::kPositionNoise),
                                Rng(seed, Stream::kPositionDropout));
  SampledSensor velocity_sensor(scenario.velocity_sensor, Rng(seed, Stream::kVelocityNoise),
                                Rng(seed, Stream::kVelocityDropout));

  auto input = [&](double t) { return known_input(t) + uncertainty(t); };

  SimulationResult result;
  Metrics& m = result.metrics;
  SettlingTracker position_settling(scenario.position_tolerance_m);
  SettlingTracker uncertainty_settling(scenario.uncertainty_tolerance);

  // The baseline fuses each fresh reading once (a reading held through an outage is not new).
  std::optional<KalmanBaseline> baseline;
  if (scenario.baseline) baseline.emplace(*scenario.baseline);
  KalmanState kf;
  bool fresh_position = false, fresh_velocity = false;

  PlantState x{scenario.x1_initial_m, scenario.x2_initial_m_per_s};
  CorrectorState c;
  ObserverState o;
  double y1 = 0.0, y2 = 0.0, d = 0.0;

  // Event times are integer multiples of each period, so no rounding error accumulates; events
  // closer than `tol` are simultaneous.
  const double p_pos = position_sensor.period_s();
  const double p_vel = velocity_sensor.period_s();
  const double tol = 1e-9 * std::min({p_pos, p_vel, ts, scenario.plant_step_s});
  const double h_max = scenario.plant_step_s;
  std::int64_t i_pos = 0, i_vel = 0, k = 0;
  double t_pos = 0.0, t_vel = 0.0, t_est = 0.0;
  double t = 0.0;
  // h and sigma at the current time t, kept from the last plant sub-step so the estimator
  // sample reuses them.
  double h_now = known_input(0.0);
  double sigma_now = uncertainty(0.0);

  while (true) {
    const double t_next = std::min({t_pos, t_vel, t_est});
    if (t_next > duration + tol) break;

    // Plant: RK4 from t to t_next in equal sub-steps no longer than the plant step.
    if (t_next > t + tol) {
      const auto [n, hs] = detail::substeps(t_next - t, h_max);
      for (std::int64_t i = 0; i < n; ++i) {
        const double t0 = t + static_cast<double>(i) * hs;
        const double u_mid = input(t0 + 0.5 * hs);
        const double h1 = known_input(t0 + hs);
        const double sigma1 = uncertainty(t0 + hs);
        rk4_plant_step(x, h_now + sigma_now, u_mid, h1 + sigma1, hs);
        h_now = h1;
        sigma_now = sigma1;
      }
      t = t_next;
    }

    if (t_pos <= t + tol) {
      d = large_error(t);
      y1 = position_sensor.sample(t, x.x1 + d);
      fresh_position = fresh_position || !position_sensor.in_dropout();
      t_pos = static_cast<double>(++i_pos) * p_pos;
    }
    if (t_vel <= t + tol) {
      y2 = velocity_sensor.sample(t, x.x2);
      fresh_velocity = fresh_velocity || !velocity_sensor.in_dropout();
      t_vel = static_cast<double>(++i_vel) * p_vel;
    }
    if (t_est <= t + tol) {
      if (k == 0 && scenario.estimator_start == EstimatorStart::kMeasurement) {
        c = {y1, y2};
        o = {y2, 0.0};
      }
      if (baseline) {
        if (k == 0) {
          kf = baseline->initial(y1, y2);
        } else {
          if (fresh_position) baseline->update_position(kf, y1);
          if (fresh_velocity) baseline->update_velocity(kf, y2);
        }
        fresh_position = fresh_velocity = false;
      }
      const double sigma = sigma_now;
      const double e_pos = c.x1 - x.x1;
      const double e_unc = o.x4 - sigma;
      position_settling.add(t, e_pos);
      uncertainty_settling.add(t, e_unc);
      if (t >= scenario.settle_after_s - tol) {
        m.position_error.add(e_pos);
        m.velocity_error.add(c.x2 - x.x2);
        m.observer_velocity_error.add(o.x3 - x.x2);
        m.uncertainty_error.add(e_unc);
        m.measurement_error.add(y1 - x.x1);
        m.velocity_measurement_error.add(y2 - x.x2);
        if (baseline) {
          m.baseline_position_error.add(kf.x[0] - x.x1);
          m.baseline_velocity_error.add(kf.x[1] - x.x2);
        }
      }
      const double h = h_now;
      if (options.trace && k % options.trace_decimation == 0) {
        constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
        options.trace({t, x.x1, x.x2, sigma, h, d, y1, y2, c.x1, c.x2, o.x3, o.x4,
                       baseline ? kf.x[0] : kNone, baseline ? kf.x[1] : kNone});
      }
      corrector.step(c, y1, y2, ts, method);
      observer.step(o, y2, h, ts, method);
      if (baseline) baseline->predict(kf, h, ts);
      ++k;
      // NaN fails every comparison, so this also catches non-finite states.
      constexpr double kLimit = 1e12;
      if (!(std::fabs(c.x1) < kLimit && std::fabs(c.x2) < kLimit && std::fabs(o.x3) < kLimit &&
            std::fabs(o.x4) < kLimit && std::fabs(x.x1) < kLimit && std::fabs(x.x2) < kLimit &&
            std::isfinite(y1) && std::isfinite(y2))) {
        Divergence at{k,
                      t,
                      {{"xh1", c.x1},
                       {"xh2", c.x2},
                       {"xh3", o.x3},
                       {"xh4", o.x4},
                       {"x1", x.x1},
                       {"x2", x.x2}}};
        std::ostringstream msg;
        msg.precision(6);
        msg << "diverged at t = " << t << " s (estimator step " << k << "):";
        for (std::size_t i = 0; i < at.state.size(); ++i) {
          msg << (i == 0 ? " " : ", ") << at.state[i].first << " = " << at.state[i].second;
        }
        result.divergence = std::move(at);
        result.status = SimulationStatus::kDiverged;
        result.message = msg.str();
        result.end_time_s = t;
        result.estimator_steps = k;
        return result;
      }
      t_est = static_cast<double>(k) * ts;
    }
  }
  m.position_settling_time_s = position_settling.settling_time();
  m.uncertainty_settling_time_s = uncertainty_settling.settling_time();
  result.end_time_s = t;
  result.estimator_steps = k;
  return result;
}

}  // namespace decotune
