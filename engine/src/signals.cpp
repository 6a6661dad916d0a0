#include "decotune/engine/signals.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace decotune {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}

Signal::Signal(const SignalSpec& spec, Rng rng) {
  using K = SignalComponent::Kind;
  for (const auto& c : spec.components) {
    switch (c.kind) {
      case K::kConstant:
        constant_ += c.value;
        break;
      case K::kSine:
        sines_.push_back({c.amplitude, kTwoPi * c.frequency_hz, c.phase_rad});
        break;
      case K::kStep:
        steps_.push_back(c);
        break;
      case K::kRamp:
        ramps_.push_back(c);
        break;
      case K::kRandom: {
        // Each sine carries rms^2 / count of the power: amplitude rms sqrt(2 / count).
        const int n = std::max(c.count, 1);
        const double amplitude = c.rms * std::sqrt(2.0 / n);
        for (int i = 0; i < n; ++i) {
          const double f = c.bandwidth_hz * (1.0 - rng.uniform());  // (0, bandwidth]
          const double phase = kTwoPi * rng.uniform();
          sines_.push_back({amplitude, kTwoPi * f, phase});
        }
        break;
      }
    }
  }
  constant_only_ = sines_.empty() && steps_.empty() && ramps_.empty();
}

double Signal::evaluate(double t) const noexcept {
  double v = constant_;
  for (const auto& s : sines_) v += s.amplitude * std::sin(s.omega * t + s.phase);
  for (const auto& s : steps_) {
    if (t >= s.time_s) v += s.value;
  }
  for (const auto& r : ramps_) {
    if (t > r.start_s) v += r.slope * (std::min(t, r.end_s) - r.start_s);
  }
  return v;
}

double derivative_bound(const SignalSpec& spec) noexcept {
  using K = SignalComponent::Kind;
  double b = 0.0;
  for (const auto& c : spec.components) {
    switch (c.kind) {
      case K::kSine:
        b += std::fabs(c.amplitude) * kTwoPi * std::fabs(c.frequency_hz);
        break;
      case K::kRamp:
        b += std::fabs(c.slope);
        break;
      case K::kRandom:
        b += std::fabs(c.rms) * std::sqrt(2.0 * std::max(c.count, 1)) * kTwoPi *
             std::fabs(c.bandwidth_hz);
        break;
      case K::kConstant:
      case K::kStep:
        break;
    }
  }
  return b;
}

double value_bound(const SignalSpec& spec) noexcept {
  using K = SignalComponent::Kind;
  double b = 0.0;
  for (const auto& c : spec.components) {
    switch (c.kind) {
      case K::kConstant:
      case K::kStep:
        b += std::fabs(c.value);
        break;
      case K::kSine:
        b += std::fabs(c.amplitude);
        break;
      case K::kRandom:
        // As the constructor draws it: max(count, 1) sines of amplitude rms sqrt(2 / count).
        b += std::fabs(c.rms) * std::sqrt(2.0 * std::max(c.count, 1));
        break;
      case K::kRamp:
        // slope (min(t, end_s) - start_s) for t > start_s, 0 before: at most |slope| |end - start|
        // (a ramp that ends before it starts holds slope (end_s - start_s) for t > start_s).
        if (c.slope != 0.0) {
          b += std::isfinite(c.end_s) ? std::fabs(c.slope) * std::fabs(c.end_s - c.start_s)
                                      : std::numeric_limits<double>::infinity();
        }
        break;
    }
  }
  return b;
}

double Signal::derivative_bound() const noexcept {
  double b = 0.0;
  for (const auto& s : sines_) b += std::fabs(s.amplitude * s.omega);
  for (const auto& r : ramps_) b += std::fabs(r.slope);
  return b;
}

MeasurementError::MeasurementError(const MeasurementErrorSpec& spec, Rng rng)
    : spec_(spec), rng_(rng) {
  using K = ErrorComponent::Kind;
  for (const auto& c : spec.components) {
    if (c.kind == K::kJumps) {
      Jumps j{c.amplitude, c.rate_hz, c.amplitude * (2.0 * rng_.uniform() - 1.0), 0.0};
      j.next_jump_s = c.rate_hz > 0.0 ? rng_.exponential(1.0 / c.rate_hz) : 1e300;
      jumps_.push_back(j);
    } else if (c.kind == K::kGaussMarkov) {
      markov_.push_back({c.std, c.tau_s, c.std * rng_.normal()});  // stationary start
    }
  }
}

double MeasurementError::evaluate(double t) noexcept {
  using K = ErrorComponent::Kind;
  const double dt = std::max(t - last_t_, 0.0);
  last_t_ = std::max(t, last_t_);
  double v = 0.0;
  for (auto& j : jumps_) {
    if (t >= j.next_jump_s) {
      // Only the last jump before t matters, and a Poisson process is memoryless: one new level,
      // and the next jump an exponential time after t. O(1) whatever the rate.
      j.level = j.amplitude * (2.0 * rng_.uniform() - 1.0);
      j.next_jump_s = t + rng_.exponential(1.0 / j.rate_hz);
    }
    v += j.level;
  }
  for (auto& m : markov_) {
    if (dt > 0.0) {
      // Exact discretisation of db = -b/tau dt + sqrt(2/tau) std dW over dt.
      const double phi = std::exp(-dt / m.tau_s);
      m.value = phi * m.value + m.std * std::sqrt(1.0 - phi * phi) * rng_.normal();
    }
    v += m.value;
  }
  for (const auto& c : spec_.components) {
    switch (c.kind) {
      case K::kConstant:
        v += c.value;
        break;
      case K::kStep:
        if (t >= c.time_s) v += c.value;
        break;
      case K::kSine:
        v += c.amplitude * std::sin(kTwoPi * c.frequency_hz * t + c.phase_rad);
        break;
      case K::kDrift:
        v += c.rate_per_s * t;
        break;
      case K::kJumps:
      case K::kGaussMarkov:
        break;
    }
  }
  return std::clamp(v, -spec_.bound_m, spec_.bound_m);
}

}  // namespace decotune
