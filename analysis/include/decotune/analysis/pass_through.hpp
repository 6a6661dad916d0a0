#pragma once
// What the scenario's sensor noise does to the estimates, predicted at the operating point the
// scenario sets (docs/theory.md section 7a). The corrector's two terms are described together:
// the position error's amplitude comes from the scenario's GPS error, the velocity error's from
// the model itself (corrector_balance), and where the radar's reading steps by more than that
// velocity error the velocity term no longer has a quasi-linear description: it pins xh2 to y2,
// xh1 integrates y2, and the GPS enters only through what the velocity term lets through of the
// position term (the pull).

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"

namespace decotune::analysis {

/// Gain of sig(x, a) for a zero-mean Gaussian input of standard deviation sigma > 0 (the
/// random-input describing function, statistical linearisation):
///   E[x sig(x, a)] / sigma^2 = 2^((a+1)/2) Gamma(a/2 + 1) / sqrt(pi) * sigma^(a-1).
double random_input_gain(double a, double sigma);

/// Density of the difference of two independent draws of `noise` at x (the step of a held
/// reading between two fresh samples). Closed forms for gaussian, laplace, uniform and the
/// outlier mixture; a numerical convolution for student-t; 0 everywhere for none.
double difference_density(const NoiseModel& noise, double x);

/// Mean square about its own mean, over a window of length L (s), of a stationary first-order
/// process of rate g (1/s) driven with intensity q (units^2/s; its variance is q / (2 g)):
///   q / (2 g) h(g L),   h(x) = 1 - 2/x + 2 (1 - e^-x)/x^2,
/// which is q L (1/6 - g L/24 + ...) for a slow process (a random walk's window variance q L/6,
/// also at g = 0) and q / (2 g) (1 - 2/(g L)) for a fast one. No window (L <= 0) gives the
/// stationary variance, +inf for a walk that nothing holds.
double window_mean_square(double q, double g, double window);

/// The same for a stationary process of two-sided spectral density `spectrum(w)` (units^2 s/rad,
/// so that its variance is the integral over w of spectrum / (2 pi)) passed through a filter of
/// squared gain `gain2(w)`: the integral over w > 0 of spectrum gain2 (1 - sinc^2(w L / 2)) / pi,
/// by the trapezoid rule in log w, 100 points a decade from 1e-12 to 1e12 rad/s (the integrand
/// falls off as w^2 below the window's and the process's rates and as 1/w^2 above them).
double window_mean_square(const std::function<double(double)>& spectrum,
                          const std::function<double(double)>& gain2, double window);

/// The pinned semi-implicit corrector's answer to the radar: after a fresh reading moves y2 by
/// u, the velocity error relaxes through steps_per_reading steps, each passing the share r_k of
/// a constant position term; R is their sum. Its mean and mean square over u, whose density is
/// difference_density(noise, .). `c` is Ts c2, `a` alpha_c.
struct DitherShare {
  double mean;         ///< E[R]
  double mean_square;  ///< E[R^2]
};
DitherShare dither_share(const NoiseModel& noise, double step_std, double c, double a,
                         int steps_per_reading);

enum class CorrectorRegime {
  /// Both terms follow their describing-function gains at the balanced amplitudes.
  kQuasiLinear,
  /// The radar's steps exceed the balanced velocity error: xh2 is pinned to y2, xh1 integrates
  /// y2, and the GPS pulls through the position term only as far as the velocity term passes it.
  kPinned,
};
std::string_view to_string(CorrectorRegime r) noexcept;

struct CorrectorOperatingPoint {
  CorrectorBalance balance;  ///< at A_c1 = sqrt(2) times the GPS error's RMS (the scenario's)
  double position_error_std;  ///< RMS of xh1 - y1 assumed: the GPS error and noise (m)
  double velocity_step_std;   ///< RMS of the radar reading's step between fresh samples (m/s)
  CorrectorRegime regime;
  /// Pinned, semi-implicit: the share E[R] / H2 of the position term that reaches xh2 per step,
  /// averaged over the radar's steps (0 without radar noise or when quasi-linear).
  double dither_share;
  /// The GPS error's effective gain into xh1' (1/s): the low-pass g/(s + g) it passes through.
  double pull_gain;
};

/// A predicted RMS, or none with the reason. Noise passed is what varies within the scenario's
/// metric window: its RMS about its mean there (an offset the noise left before the window, at
/// the start for instance, is not counted).
struct Prediction {
  std::optional<double> value;
  std::string model;  ///< which model gave the value, or why there is none
};

struct CorrectorPassThrough {
  CorrectorOperatingPoint operating_point;
  Prediction position_noise;  ///< RMS of the position sensor's noise n1 in xh1 (m)
  Prediction velocity_noise;  ///< RMS of the velocity sensor's noise n2 in xh1 (m)
  /// RMS of the large error d in xh1 (m): what the corrector fails to reject of it.
  Prediction large_error;
};

/// The corrector on the scenario of `context` at Ts by `scheme`. Precondition: the corrector's
/// gains are > 0 (throws std::domain_error otherwise). The explicit schemes get the
/// semi-implicit step's prediction, marked so in `model`: their response to the radar's steps
/// (their discrete orbits, docs/theory.md section 4) is not modelled. `design_amplitude` (A_c1,
/// m) stands in for the GPS error's amplitude where the context gives none.
CorrectorPassThrough corrector_pass_through(const CorrectorParams& p, Discretisation scheme,
                                            double ts, const RuleContext& context,
                                            double design_amplitude);

/// RMS of the velocity sensor's noise in xh4 (m/s^2) through b0 s/(s^2 + b1 s + b0) at A_o, over
/// the metric window.
Prediction observer_pass_through(const ObserverParams& p, double ts, const RuleContext& context,
                                 double observer_amplitude);

}  // namespace decotune::analysis
