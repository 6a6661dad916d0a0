#pragma once
// The quadrotor of section 5: the motion equations (20), the force and torque map (21) with the
// parameters of Table I, the thrust and attitude set-points that follow from a position control
// vector u_p, and the mixer that inverts eq. (21) for the four rotor forces.
//
// Frames and signs are the paper's: x, y, z inertial with z up (h_3 = u_z/m - g); psi, theta,
// phi the yaw, pitch and roll angles. The paper's model treats each angle as a double integrator
// of its torque (eq. 20, h_4..h_6 = u/J): no gyroscopic coupling and no Euler-rate kinematics,
// and that is what is implemented here.
//
// A Quadrotor is an immutable description built from its parameters; the flight state lives apart
// in a QuadrotorState, so one model can run in many threads.

#include <array>
#include <cstddef>
#include <span>
#include <string>

namespace decotune {

namespace detail {
struct AttitudeTrig;
}  // namespace detail

/// Parameters of the quadrotor. Defaults are Table I; the drag coefficients default to 0 (the
/// flight experiment of section 6) and the section 6 uncertainty run sets them to
/// k_x = k_y = k_z = 0.01, k_psi = k_theta = k_phi = 0.012.
struct QuadrotorParams {
  double m{2.01};        ///< mass (kg)
  double g{9.81};        ///< gravity acceleration (m/s^2)
  double l{0.2};         ///< distance between each rotor and the centre of gravity (m)
  double j_psi{2.5};     ///< moment of inertia about yaw (kg m^2)
  double j_theta{1.25};  ///< moment of inertia about pitch (kg m^2)
  double j_phi{1.25};    ///< moment of inertia about roll (kg m^2)
  double b{2.923e-3};    ///< rotor force coefficient, F_i = b w_i^2 (N s^2/rad^2)
  double k{5e-4};        ///< rotor torque coefficient, Q_i = k w_i^2 (N m s^2/rad^2)
  /// Largest force one rotor can give (N); every rotor force is clamped to [0, f_max]. The paper
  /// gives no limit. Default: 2.5 times the hover force of Table I, 2.5 m g / 4 = 12.32 N per
  /// rotor (thrust-to-weight 2.5, usual for a small quadrotor). It is a fixed number: it does not
  /// follow m or g when those are changed.
  double f_max{2.5 * 2.01 * 9.81 / 4.0};
  double k_x{0.0};  ///< translational drag along x (N s/m), sigma_1 of eq. (20)
  double k_y{0.0};  ///< translational drag along y (N s/m), sigma_2
  double k_z{0.0};  ///< translational drag along z (N s/m), sigma_3
  /// Yaw drag, sigma_4 (N m s/rad: eq. (20) multiplies psi' by it without l; section 6 prints
  /// its value in N s/rad, like k_theta and k_phi).
  double k_psi{0.0};
  double k_theta{0.0};  ///< pitch drag (N s/rad: eq. (20) multiplies it by l), sigma_5
  double k_phi{0.0};    ///< roll drag (N s/rad: eq. (20) multiplies it by l), sigma_6

  /// Whether the model can be simulated with these values: every value finite; m, g, l, the
  /// three inertias, b and f_max > 0; k and the six drag coefficients >= 0 (g > 0: a multirotor
  /// in zero gravity has no hover to regulate about, and its set-points are not defined at rest). Whether f_max can hold
  /// the vehicle up (4 f_max > m g) is the user's design question, not checked here.
  /// On failure writes the reason (naming the field) to *why when why != nullptr.
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;

  friend bool operator==(const QuadrotorParams&, const QuadrotorParams&) = default;
};

/// The flight state: the six coordinates x_1..x_6 of eq. (20) and their rates.
struct QuadrotorState {
  double x{0.0};          ///< position (m)
  double y{0.0};          ///< position (m)
  double z{0.0};          ///< altitude, up (m)
  double vx{0.0};         ///< x' (m/s)
  double vy{0.0};         ///< y' (m/s)
  double vz{0.0};         ///< z' (m/s)
  double psi{0.0};        ///< yaw (rad)
  double theta{0.0};      ///< pitch (rad)
  double phi{0.0};        ///< roll (rad)
  double psi_dot{0.0};    ///< psi' (rad/s)
  double theta_dot{0.0};  ///< theta' (rad/s)
  double phi_dot{0.0};    ///< phi' (rad/s)
  friend bool operator==(const QuadrotorState&, const QuadrotorState&) = default;
};

/// The four rotor forces F_i = b w_i^2 (N), numbered as in eq. (21).
struct RotorForces {
  double f1{0.0};
  double f2{0.0};
  double f3{0.0};
  double f4{0.0};
  friend bool operator==(const RotorForces&, const RotorForces&) = default;
};

/// The unmodelled uncertainties Delta of eq. (20): forces on the position dynamics (N) and torques
/// on the attitude dynamics (N m). They enter sigma_i beside the drag terms.
struct QuadrotorDelta {
  double x{0.0};      ///< Delta_x (N)
  double y{0.0};      ///< Delta_y (N)
  double z{0.0};      ///< Delta_z (N)
  double psi{0.0};    ///< Delta_psi (N m)
  double theta{0.0};  ///< Delta_theta (N m)
  double phi{0.0};    ///< Delta_phi (N m)
  friend bool operator==(const QuadrotorDelta&, const QuadrotorDelta&) = default;
};

/// The position control vector u_p = (u_x, u_y, u_z) of eqs. (21) and (25) (N, inertial frame).
struct PositionControl {
  double ux{0.0};
  double uy{0.0};
  double uz{0.0};
  friend bool operator==(const PositionControl&, const PositionControl&) = default;
};

/// The attitude control vector u_a = (u_psi, u_theta, u_phi) of eqs. (21) and (26) (N m).
struct AttitudeControl {
  double u_psi{0.0};
  double u_theta{0.0};
  double u_phi{0.0};
  friend bool operator==(const AttitudeControl&, const AttitudeControl&) = default;
};

/// Total thrust and attitude set-points that realise a position control vector u_p.
struct AttitudeSetpoint {
  double thrust{0.0};  ///< F = |u_p| (N)
  double psi{0.0};     ///< yaw, as given (rad)
  double theta{0.0};   ///< theta_d (rad), in (-pi, pi]; in (-pi/2, pi/2) when u_z > 0
  double phi{0.0};     ///< phi_d (rad), in [-pi/2, pi/2]
  friend bool operator==(const AttitudeSetpoint&, const AttitudeSetpoint&) = default;
};

/// Rotor forces from the mixer.
struct MixerResult {
  RotorForces forces;     ///< the exact solution of eq. (21), each clamped to [0, f_max] (N)
  RotorForces unclamped;  ///< the exact solution before clamping (N)
  bool saturated{false};  ///< whether any force was clamped: then eq. (21) is not met exactly
};

/// Eq. (21), first line: the inertial force of total thrust F (N) at attitude (psi, theta, phi)
/// (rad):
///   u_x = (c_psi s_theta c_phi + s_psi s_phi) F
///   u_y = (s_psi s_theta c_phi - c_psi s_phi) F
///   u_z = c_theta c_phi F
[[nodiscard]] PositionControl position_control(double thrust, double psi, double theta,
                                               double phi) noexcept;

/// The set-points that make eq. (21) give u_p at yaw psi (rad). Not printed in the paper; with
/// a = c_psi u_x + s_psi u_y and c = s_psi u_x - c_psi u_y, eq. (21) gives
///   c = (s_psi^2 + c_psi^2) s_phi F = s_phi F,
///   a = (c_psi^2 + s_psi^2) s_theta c_phi F = s_theta c_phi F,   u_z = c_theta c_phi F,
/// and u_x^2 + u_y^2 + u_z^2 = a^2 + c^2 + u_z^2 = F^2 (u_p / F is the third column of a
/// rotation). Hence, taking c_phi >= 0 (phi_d in [-pi/2, pi/2]), c_phi F = hypot(a, u_z) and
///   F = |u_p|,  phi_d = asin(c / F) = atan2(c, hypot(a, u_z)),  theta_d = atan2(a, u_z),
/// the atan2 for theta_d being right in every quadrant because c_phi >= 0.
/// phi_d is computed by the atan2 form: the same angle as DESIGN.md's asin(c / F), but its
/// argument never leaves the domain (rounding can make |c / F| exceed 1, which asin would turn
/// into NaN without a clamp), and it keeps full accuracy near |phi_d| = pi/2, where asin of a
/// rounded argument loses half the digits (u_p reproduced only to ~1e-8 relative).
/// Degenerate cases, none of which gives NaN for finite input:
///   - F = 0: thrust 0, phi_d = theta_d = 0 (level; any attitude realises u_p = 0);
///   - a = u_z = 0 (u_p horizontal and perpendicular to the heading (c_psi, s_psi), so
///     phi_d = +-pi/2): theta_d = atan2(0, 0) = 0; any theta_d realises u_p there.
[[nodiscard]] AttitudeSetpoint attitude_setpoint(const PositionControl& u_p, double psi) noexcept;

/// The quadrotor of eqs. (20)-(21):
///   x'' = u_x/m + sigma_1,        sigma_1 = (-k_x x' + Delta_x)/m
///   y'' = u_y/m + sigma_2,        sigma_2 = (-k_y y' + Delta_y)/m
///   z'' = u_z/m - g + sigma_3,    sigma_3 = (-k_z z' + Delta_z)/m
///   psi''   = u_psi/J_psi + sigma_4,     sigma_4 = (-k_psi psi' + Delta_psi)/J_psi
///   theta'' = u_theta/J_theta + sigma_5, sigma_5 = (-l k_theta theta' + Delta_theta)/J_theta
///   phi''   = u_phi/J_phi + sigma_6,     sigma_6 = (-l k_phi phi' + Delta_phi)/J_phi
/// with (u_x, u_y, u_z) = position_control(F, psi, theta, phi), F = F_1 + F_2 + F_3 + F_4, and
///   u_psi = (k/b)(F_1 - F_2 + F_3 - F_4),  u_theta = (F_3 - F_1) l,  u_phi = (F_2 - F_4) l.
/// Rotor forces are clamped to [0, f_max] before use (F_i = b w_i^2 >= 0, and the rotor limit).
/// Inputs are expected finite; non-finite inputs propagate into the state, where the simulator
/// detects them.
class Quadrotor {
 public:
  /// Precondition: params.is_valid(); throws std::invalid_argument otherwise.
  explicit Quadrotor(const QuadrotorParams& params);

  [[nodiscard]] const QuadrotorParams& params() const noexcept { return params_; }

  /// m g / 4 (N): the force of each rotor at hover with level attitude and no uncertainty.
  [[nodiscard]] double hover_force() const noexcept { return 0.25 * params_.m * params_.g; }

  /// Each force clamped to [0, f_max].
  [[nodiscard]] RotorForces clamp(const RotorForces& forces) const noexcept;

  /// Eq. (21), second line, on the forces as given (not clamped).
  [[nodiscard]] AttitudeControl attitude_control(const RotorForces& forces) const noexcept;

  /// Inverts eq. (21) for the rotor forces that give total thrust F (N) and torques u_a (N m):
  /// with Y = (b/k) u_psi,
  ///   F_1 = ((F + Y)/2 - u_theta/l)/2,   F_3 = ((F + Y)/2 + u_theta/l)/2,
  ///   F_2 = ((F - Y)/2 + u_phi/l)/2,     F_4 = ((F - Y)/2 - u_phi/l)/2,
  /// the unique solution of the 4x4 system; then each is clamped to [0, f_max].
  [[nodiscard]] MixerResult mix(double thrust, const AttitudeControl& u_a) const noexcept;

  /// delta_p and delta_a of eqs. (20) and (25), the uncertainty forces and torques: Delta minus
  /// the drag, (Delta_x - k_x x', Delta_y - k_y y', Delta_z - k_z z' (N), Delta_psi - k_psi psi',
  /// Delta_theta - l k_theta theta', Delta_phi - l k_phi phi' (N m)); sigma_i is this over m or J.
  [[nodiscard]] QuadrotorDelta uncertainty(const QuadrotorState& s,
                                           const QuadrotorDelta& delta) const noexcept;

  /// The known part h of each channel's acceleration in eq. (20), order x, y, z, psi, theta, phi:
  /// u_x/m, u_y/m, u_z/m - g (m/s^2) and u_psi/J_psi, u_theta/J_theta, u_phi/J_phi (rad/s^2), for
  /// the rotor forces (clamped here) at the attitude (psi, theta, phi). With the true attitude it
  /// is the plant's; with an estimated one it is what a flight computer knows.
  [[nodiscard]] std::array<double, 6> known_acceleration(const RotorForces& forces, double psi,
                                                         double theta, double phi) const noexcept;

  /// The right-hand side of eqs. (20)-(21) at state s, rotor forces `forces` (clamped here) and
  /// uncertainties `delta`. The result's fields are the time derivatives of the fields of s
  /// (x' = vx, ..., vx' = x'', ..., psi_dot' = psi'', ...).
  [[nodiscard]] QuadrotorState derivative(const QuadrotorState& s, const RotorForces& forces,
                                          const QuadrotorDelta& delta) const noexcept;

  /// One classical fourth-order Runge-Kutta step of length dt (s), with `forces` (clamped) and
  /// `delta` held over the step (zero-order hold, as a controller's output is).
  void step(QuadrotorState& s, const RotorForces& forces, const QuadrotorDelta& delta,
            double dt) const noexcept;

  /// deltas.size() steps of step() in a row, the i-th with deltas[i], all with `forces`. The
  /// same to rounding as calling step() for each, and cheaper: the attitude's sines and cosines
  /// are carried from one step to the next instead of evaluated anew, and evaluated afresh
  /// every kFreshTrigSteps steps so that their rounding errors cannot build up.
  void integrate(QuadrotorState& s, const RotorForces& forces,
                 std::span<const QuadrotorDelta> deltas, double dt) const noexcept;
  static constexpr std::size_t kFreshTrigSteps = 32;

 private:
  // Clamped thrust and torques, computed once per step: they are constant over it.
  struct Inputs {
    double thrust;  // F (N)
    AttitudeControl torques;
  };
  [[nodiscard]] Inputs inputs(const RotorForces& forces) const noexcept;
  [[nodiscard]] std::array<double, 6> known(const Inputs& in,
                                            const detail::AttitudeTrig& r) const noexcept;
  // The right-hand side at s, whose attitude has the sines and cosines r.
  [[nodiscard]] QuadrotorState rates(const QuadrotorState& s, const detail::AttitudeTrig& r,
                                     const Inputs& in, const QuadrotorDelta& delta) const noexcept;
  // step() from s, whose attitude has the sines and cosines r.
  void rk4(QuadrotorState& s, const detail::AttitudeTrig& r, const Inputs& in,
           const QuadrotorDelta& delta, double dt) const noexcept;

  QuadrotorParams params_;
  double k_over_b_;  // k/b (m): yaw torque per unit of the alternating force sum
  double inv_m_{0.0};              // 1/m (1/kg)
  std::array<double, 3> inv_j_{};  // 1/J_psi, 1/J_theta, 1/J_phi (1/(kg m^2))
};

}  // namespace decotune
