#pragma once
// Time signals of the uncertain double integrator, eq. (11): the known input h(t), the
// uncertainty sigma(t) (Assumption 3.1: bounded derivative) and the large measurement error
// d(t) with |d| <= L_d. A spec is a plain description; the runtime object built from a spec and
// a seeded generator evaluates it.

#include <optional>
#include <string_view>
#include <vector>

#include "decotune/engine/random.hpp"

namespace decotune {

/// One term of a signal. Which fields are read depends on `kind`.
struct SignalComponent {
  enum class Kind {
    kConstant,  ///< value
    kSine,      ///< amplitude sin(2 pi frequency_hz t + phase_rad)
    kStep,      ///< value for t >= time_s, 0 before
    kRamp,      ///< slope (t - start_s) on [start_s, end_s], held at its end value after end_s
    kRandom,    ///< band-limited random: `count` sines, frequencies uniform on
                ///< (0, bandwidth_hz], random phases, RMS `rms`; derivative bounded by
                ///< rms sqrt(2 count) 2 pi bandwidth_hz
  };
  Kind kind{Kind::kConstant};
  double value{0.0};         ///< constant / step height (signal units)
  double amplitude{0.0};     ///< sine amplitude (signal units)
  double frequency_hz{0.0};  ///< sine frequency (Hz)
  double phase_rad{0.0};     ///< sine phase (rad)
  double time_s{0.0};        ///< step time (s)
  double start_s{0.0};       ///< ramp start (s)
  double end_s{1e300};       ///< ramp end (s)
  double slope{0.0};         ///< ramp slope (signal units per s)
  double rms{0.0};           ///< random: RMS value (signal units)
  double bandwidth_hz{0.0};  ///< random: highest frequency (Hz)
  int count{16};             ///< random: number of sines

  friend bool operator==(const SignalComponent&, const SignalComponent&) = default;
};

std::string_view to_string(SignalComponent::Kind k) noexcept;
std::optional<SignalComponent::Kind> parse_signal_kind(std::string_view name) noexcept;

/// A signal is the sum of its components (an empty signal is 0).
struct SignalSpec {
  std::vector<SignalComponent> components;
  friend bool operator==(const SignalSpec&, const SignalSpec&) = default;
};

/// An upper bound of |d/dt| of every signal the spec can produce, whatever the seed: sines
/// |amplitude| 2 pi f, ramps |slope|, random terms rms sqrt(2 count) 2 pi bandwidth_hz; steps
/// count as 0 away from their jump.
double derivative_bound(const SignalSpec& spec) noexcept;

/// An upper bound of |signal(t)| over all t of every signal the spec can produce, whatever the
/// seed: the sum of its components' bounds. Constants |value|, sines |amplitude|, steps |value|,
/// random terms rms sqrt(2 count) (the sum of their `count` sine amplitudes rms sqrt(2 / count)),
/// ramps |slope| |end_s - start_s| (their held end value) and +inf for a ramp without a finite
/// end. For a single component the bound is attained (a sine at its crest, a ramp at its end);
/// for a sum of sines it is the supremum, approached as their phases align.
double value_bound(const SignalSpec& spec) noexcept;

/// A signal ready to evaluate at any time: random components are drawn once at construction, so
/// evaluation is a pure function of t (the plant integrator may evaluate it at any stage time).
class Signal {
 public:
  Signal() = default;
  Signal(const SignalSpec& spec, Rng rng);

  [[nodiscard]] double operator()(double t) const noexcept {
    return constant_only_ ? constant_ : evaluate(t);
  }
  /// An upper bound of |d/dt signal| over all t (for Assumption 3.1's L_sigma); steps count as 0
  /// away from their jump.
  [[nodiscard]] double derivative_bound() const noexcept;

 private:
  struct Sine {
    double amplitude, omega, phase;
  };
  std::vector<Sine> sines_;
  std::vector<SignalComponent> steps_;
  std::vector<SignalComponent> ramps_;
  double constant_{0.0};
  bool constant_only_{true};  // no sines, steps or ramps: the hot loop skips the call

  [[nodiscard]] double evaluate(double t) const noexcept;
};

/// One term of the large measurement error d(t).
struct ErrorComponent {
  enum class Kind {
    kConstant,     ///< value
    kStep,         ///< value for t >= time_s
    kSine,         ///< amplitude sin(2 pi frequency_hz t + phase_rad): slow oscillating drift
    kDrift,        ///< rate_per_s * t: slow linear drift (bounded by the clamp to +-L_d)
    kJumps,        ///< piecewise constant: at Poisson times of rate rate_hz, jumps to a new
                   ///< level uniform on [-amplitude, amplitude]; starts at such a level
    kGaussMarkov,  ///< first-order Gauss-Markov bias, stationary std `std`, correlation time tau_s
  };
  Kind kind{Kind::kConstant};
  double value{0.0};         ///< (m)
  double time_s{0.0};        ///< (s)
  double amplitude{0.0};     ///< (m)
  double frequency_hz{0.0};  ///< (Hz)
  double phase_rad{0.0};     ///< (rad)
  double rate_per_s{0.0};    ///< drift rate (m/s)
  double rate_hz{0.0};       ///< jump rate (1/s)
  double std{0.0};           ///< Gauss-Markov stationary standard deviation (m)
  double tau_s{1.0};         ///< Gauss-Markov correlation time (s)

  friend bool operator==(const ErrorComponent&, const ErrorComponent&) = default;
};

std::string_view to_string(ErrorComponent::Kind k) noexcept;
std::optional<ErrorComponent::Kind> parse_error_kind(std::string_view name) noexcept;

/// d(t) = clamp(sum of components, -bound_m, bound_m): the bound L_d of eq. (11) holds exactly.
struct MeasurementErrorSpec {
  double bound_m{0.0};  ///< L_d (m); the sum is clamped to [-L_d, L_d]
  std::vector<ErrorComponent> components;
  friend bool operator==(const MeasurementErrorSpec&, const MeasurementErrorSpec&) = default;
};

/// The measurement error as a process advanced in time. Queries must come at non-decreasing t
/// (it is sampled by the position sensor at its sample times); Gauss-Markov components are
/// propagated exactly between queries.
class MeasurementError {
 public:
  MeasurementError() = default;
  MeasurementError(const MeasurementErrorSpec& spec, Rng rng);

  /// d(t) for t >= the previous query's t.
  double operator()(double t) noexcept { return spec_.components.empty() ? 0.0 : evaluate(t); }

 private:
  struct Jumps {
    double amplitude, rate_hz, level, next_jump_s;
  };
  struct GaussMarkov {
    double std, tau_s, value;
  };
  MeasurementErrorSpec spec_;
  Rng rng_{0};
  std::vector<Jumps> jumps_;
  std::vector<GaussMarkov> markov_;
  double last_t_{0.0};

  double evaluate(double t) noexcept;
};

}  // namespace decotune
