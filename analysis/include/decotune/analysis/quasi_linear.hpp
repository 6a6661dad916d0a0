#pragma once
// Quasi-linear models of the corrector and the observer (section 4.2): each fractional term
// replaced by its describing-function gain at the amplitude of its error, which leaves a
// second-order linear filter per estimator.
//
// Corrector (eq. 13), with A_c1 the amplitude of xh1 - y1 and A_c2 that of xh2 - y2 (the two
// are solved together: corrector_balance):
//   xh2' = -a0 (xh1 - y1) - a1 (xh2 - y2),
//   a0 = k1 Omega(rho) eps_c^(rho - 3) A_c1^(rho - 1),   a1 = k2 Omega(alpha_c) eps_c^-3
//   A_c2^(alpha_c - 1).
// (eq. 16 prints the eps exponent of a0 as -(6 - 3 alpha_c)/(2 - alpha_c); dividing
// k1 |eps e|^rho by eps^3 gives rho - 3 = -(6 - 4 alpha_c)/(2 - alpha_c), the exponent that
// eq. (18) also implies. docs/theory.md section 7.)
// Observer (eq. 14), with A_o the amplitude of xh3 - y2:
//   b1 = k4 Omega((1 + alpha_o)/2) / (eps_o A_o^((1 - alpha_o)/2)),
//   b0 = k3 Omega(alpha_o) / (eps_o^2 A_o^(1 - alpha_o)).

#include <complex>
#include <vector>

#include "decotune/engine/estimators.hpp"

namespace decotune::analysis {

/// The polynomial s^2 + a1 s + a0 with a0, a1 > 0.
struct SecondOrder {
  double a0;                                       ///< (rad/s)^2
  double a1;                                       ///< rad/s
  [[nodiscard]] double natural_frequency() const;  ///< sqrt(a0) (rad/s)
  [[nodiscard]] double damping() const;            ///< a1 / (2 sqrt(a0))
};

/// The corrector's quasi-linear model at error amplitudes A_c1 (m) and A_c2 (m/s), both > 0.
SecondOrder corrector_quasi_linear(const CorrectorParams& p, double a_c1, double a_c2);

/// The corrector's quasi-linear model with both amplitudes consistent with each other: a
/// position error of amplitude A_c1 at frequency w (a GPS error A sin(w t) with an exact
/// velocity reading) has, through the model itself, the velocity error
///   e2 / e1 = -a0 / (s + a1),   so A_c2 = a0 A_c1 / |j w + a1|
/// (docs/theory.md section 7). a0 depends on A_c1 only; a1 is the unique root of
/// a1 = k2 Omega(alpha_c) eps_c^-3 (a0 A_c1 / |j w + a1|)^(alpha_c - 1) (its left side minus
/// its right grows in log a1 with slope >= alpha_c), found by bisection in log a1.
struct CorrectorBalance {
  SecondOrder model;
  double a_c1;  ///< position-error amplitude (m)
  double a_c2;  ///< velocity-error amplitude the model gives at that amplitude (m/s)
  double w;     ///< frequency of the error the balance is taken at (rad/s)
};
/// Precondition: k1, k2 > 0, a_c1 > 0, w > 0 (throws std::domain_error otherwise).
CorrectorBalance corrector_balance(const CorrectorParams& p, double a_c1, double w);

/// The corrector's model at position-error amplitude A (m): the balance at the model's own
/// natural frequency w_c = sqrt(a0), which depends on A only.
SecondOrder corrector_at_amplitude(const CorrectorParams& p, double amplitude);

/// The observer's quasi-linear model at error amplitude A_o (m/s) > 0. Its damping
/// zeta_o = k4 Omega((1+alpha_o)/2) / (2 sqrt(k3 Omega(alpha_o))) depends on neither A_o nor eps_o.
SecondOrder observer_quasi_linear(const ObserverParams& p, double a_o);

/// A rational transfer function num(s)/den(s), coefficients from the highest power down.
struct TransferFunction {
  std::vector<double> num;
  std::vector<double> den;
  [[nodiscard]] std::complex<double> operator()(std::complex<double> s) const;
  /// Frequency response at w (rad/s).
  [[nodiscard]] std::complex<double> at(double w) const { return (*this)({0.0, w}); }
};

/// The signal paths of the quasi-linear estimators.
/// Corrector: Xh1(s) = (a0 Y1(s) + a1 Y2(s)) / (s^2 + a1 s + a0), a complementary filter.
TransferFunction position_to_estimate(const SecondOrder& c);  ///< y1 -> xh1: a0/(s^2+a1 s+a0)
TransferFunction velocity_to_estimate(const SecondOrder& c);  ///< y2 -> xh1: a1/(s^2+a1 s+a0)
/// Observer: sigma -> xh4: b0/(s^2 + b1 s + b0); noise n2 -> xh4: b0 s/(s^2 + b1 s + b0).
TransferFunction uncertainty_to_estimate(const SecondOrder& o);
TransferFunction noise_to_uncertainty_estimate(const SecondOrder& o);

/// -3 dB bandwidth of the low-pass a0/(s^2 + a1 s + a0) (rad/s):
/// w_n sqrt(1 - 2 zeta^2 + sqrt((1 - 2 zeta^2)^2 + 1)).
double low_pass_bandwidth(const SecondOrder& m);

/// Bode data on a grid of frequencies.
struct Bode {
  std::vector<double> frequency_rad_s;
  std::vector<double> magnitude_db;
  std::vector<double> phase_deg;  ///< unwrapped, starting in (-180, 180]
};
/// `points` frequencies log-spaced on [w_min, w_max] (rad/s), points >= 2.
std::vector<double> log_grid(double w_min, double w_max, int points);
Bode bode(const TransferFunction& h, const std::vector<double>& frequencies_rad_s);

}  // namespace decotune::analysis
