#pragma once
// The decoupled signal corrector (eq. 13) and uncertainty observer (eq. 14) of X. Wang,
// "Signal corrector and decoupling estimations for UAV control".
//
// A model (SignalCorrector, UncertaintyObserver) is an immutable description built from its
// parameters; the estimates live apart in a state struct, so one model can run in many threads.

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace decotune {

/// How the continuous estimators are turned into the discrete-time algorithm that flight code
/// runs every sample period Ts. The measurements (y1, y2) and the known input h are held over
/// a step (zero-order hold), as they are in firmware.
enum class Discretisation {
  /// x[k+1] = x[k] + Ts f(x[k]). One evaluation of the right-hand side per step. Chatters near
  /// zero error, where the fractional terms have unbounded local gain.
  kForwardEuler,
  /// Classical fourth-order Runge-Kutta with the inputs held over the step.
  kRk4,
  /// Backward (implicit) Euler in the estimator state with the inputs held explicitly: each step
  /// solves one scalar monotone equation, so it is well posed for every Ts and settles on the
  /// error-free fixed point without chatter (the implicit discretisation used for homogeneous
  /// differentiators).
  kSemiImplicit,
};

/// Name used in presets and on the command line: "forward-euler", "rk4", "semi-implicit".
std::string_view to_string(Discretisation d) noexcept;
/// Parses the names of to_string(); std::nullopt for anything else.
std::optional<Discretisation> parse_discretisation(std::string_view name) noexcept;

/// Parameters of the signal corrector, eq. (13). Gains are in the units that make eq. (13)
/// consistent for a channel whose position is in m (or rad) and time in s; eps_c is the
/// dimensionless time-scale parameter.
struct CorrectorParams {
  double k1{1.0};           ///< position-error gain (> 0 for the paper's stability rule)
  double k2{30.0};          ///< velocity-error gain (> 0)
  double alpha_c{0.1};      ///< fractional exponent, paper range (0, 1)
  double eps_c{1.0 / 1.2};  ///< time-scale parameter, paper range (0, 1)

  /// rho = alpha_c / (2 - alpha_c), the exponent of the position term.
  [[nodiscard]] double rho() const noexcept { return alpha_c / (2.0 - alpha_c); }

  /// Whether the corrector can be simulated with these values at all: every value finite,
  /// eps_c > 0, gains >= 0, alpha_c in [0, 1]. The paper's design rules (k > 0, alpha and eps in
  /// (0, 1), no oscillation, ...) are checked by the analysis library, not here.
  /// On failure writes the reason (naming the field) to *why when why != nullptr.
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;

  friend bool operator==(const CorrectorParams&, const CorrectorParams&) = default;
};

/// Parameters of the uncertainty observer, eq. (14).
struct ObserverParams {
  double k3{20.0};          ///< uncertainty-estimate gain (> 0)
  double k4{4.0};           ///< velocity-error gain (> 0)
  double alpha_o{0.6};      ///< fractional exponent, paper range (0, 1)
  double eps_o{1.0 / 1.1};  ///< time-scale parameter, paper range (0, 1)

  /// Same contract as CorrectorParams::is_valid().
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;

  friend bool operator==(const ObserverParams&, const ObserverParams&) = default;
};

/// The corrector's estimates. x1 estimates the position x1 (m), x2 the velocity x2 (m/s).
struct CorrectorState {
  double x1{0.0};  ///< xh1 (m)
  double x2{0.0};  ///< xh2 (m/s)
  friend bool operator==(const CorrectorState&, const CorrectorState&) = default;
};

/// The observer's estimates. x3 estimates the velocity x2 (m/s), x4 the uncertainty sigma (m/s^2).
struct ObserverState {
  double x3{0.0};  ///< xh3 (m/s)
  double x4{0.0};  ///< xh4 (m/s^2)
  friend bool operator==(const ObserverState&, const ObserverState&) = default;
};

/// Signal corrector, eq. (13):
///   xh1' = xh2
///   eps_c^3 xh2' = -k1 sig(eps_c (xh1 - y1), rho) - k2 sig(xh2 - y2, alpha_c)
/// with rho = alpha_c / (2 - alpha_c). Written as xh2' = -c1 sig(e1, rho) - c2 sig(e2, alpha_c)
/// with the precomputed c1 = k1 eps_c^(rho - 3) and c2 = k2 eps_c^-3, so the right-hand side
/// costs two powers and a step of forward Euler two `pow` calls.
class SignalCorrector {
 public:
  /// Precondition: params.is_valid(); throws std::invalid_argument otherwise.
  explicit SignalCorrector(const CorrectorParams& params);
  /// The same, for steps of sample_period_s (s) mostly: the semi-implicit step's bound z*, a
  /// power of Ts, is then computed once here rather than at every step of that length (steps of
  /// other lengths compute their own). The steps give the same numbers either way.
  SignalCorrector(const CorrectorParams& params, double sample_period_s);

  [[nodiscard]] const CorrectorParams& params() const noexcept { return params_; }

  /// The continuous right-hand side of eq. (13) at state s with measurements y1 (m), y2 (m/s).
  [[nodiscard]] CorrectorState derivative(const CorrectorState& s, double y1,
                                          double y2) const noexcept;

  /// One step of length ts (s) with y1, y2 held over the step.
  void step(CorrectorState& s, double y1, double y2, double ts, Discretisation d) const noexcept;

  void step_forward_euler(CorrectorState& s, double y1, double y2, double ts) const noexcept;
  void step_rk4(CorrectorState& s, double y1, double y2, double ts) const noexcept;
  void step_semi_implicit(CorrectorState& s, double y1, double y2, double ts) const noexcept;

  /// The derived constants: c1 = k1 eps_c^(rho-3), c2 = k2 eps_c^-3, rho.
  [[nodiscard]] double c1() const noexcept { return c1_; }
  [[nodiscard]] double c2() const noexcept { return c2_; }
  [[nodiscard]] double rho() const noexcept { return rho_; }
  /// The semi-implicit step's bound z* = (alpha_c ts c2)^(1/(1 - alpha_c)) for steps of ts (s):
  /// where the velocity term's slope exceeds 1/ts. 0 when alpha_c is 0 or 1 (no such region).
  [[nodiscard]] double z_star(double ts) const noexcept;

 private:
  CorrectorParams params_;
  double rho_;
  double c1_;
  double c2_;
  double period_{0.0};         // the step length period_z_star_ is for; 0: none
  double period_z_star_{0.0};  // z_star(period_)
};

/// Uncertainty observer, eq. (14):
///   eps_o xh3'   = eps_o xh4 - k4 sig(xh3 - y2, (alpha_o + 1)/2) + eps_o h
///   eps_o^2 xh4' = -k3 sig(xh3 - y2, alpha_o)
/// Written as xh3' = xh4 - d4 sig(e, p) + h, xh4' = -d3 sig(e, alpha_o) with d4 = k4/eps_o,
/// d3 = k3/eps_o^2, p = (alpha_o + 1)/2. Since |e|^p = sqrt(|e| |e|^alpha_o), the right-hand
/// side costs one `pow` and one `sqrt`.
class UncertaintyObserver {
 public:
  /// Precondition: params.is_valid(); throws std::invalid_argument otherwise.
  explicit UncertaintyObserver(const ObserverParams& params);

  [[nodiscard]] const ObserverParams& params() const noexcept { return params_; }

  /// The continuous right-hand side of eq. (14) with measurement y2 (m/s) and known input
  /// h (m/s^2).
  [[nodiscard]] ObserverState derivative(const ObserverState& s, double y2,
                                         double h) const noexcept;

  /// One step of length ts (s) with y2, h held over the step.
  void step(ObserverState& s, double y2, double h, double ts, Discretisation d) const noexcept;

  void step_forward_euler(ObserverState& s, double y2, double h, double ts) const noexcept;
  void step_rk4(ObserverState& s, double y2, double h, double ts) const noexcept;
  void step_semi_implicit(ObserverState& s, double y2, double h, double ts) const noexcept;

  [[nodiscard]] double d3() const noexcept { return d3_; }
  [[nodiscard]] double d4() const noexcept { return d4_; }

 private:
  ObserverParams params_;
  double d3_;
  double d4_;
};

/// The semi-implicit steps of n channels' correctors and observers, the i-th of each with
/// y1[i], y2[i] and h[i] (all spans of n): the same numbers as the correctors[i] and
/// observers[i] step_semi_implicit() calls one after the other, in less time. Each step's
/// scalar solve waits on its pow calls; here the 2n solves advance together, one evaluation
/// each per round, and the processor overlaps their evaluations.
void step_semi_implicit(std::span<const SignalCorrector> correctors,
                        std::span<const UncertaintyObserver> observers, std::span<CorrectorState> c,
                        std::span<ObserverState> o, std::span<const double> y1,
                        std::span<const double> y2, std::span<const double> h, double ts) noexcept;

}  // namespace decotune
