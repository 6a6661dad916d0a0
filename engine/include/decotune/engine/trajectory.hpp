#pragma once
// The desired trajectory of the section 6 experiment: take off and climb to 3 m, then fly a
// circle of radius 5 m at 1 m/s at that altitude. The paper prints only this sentence (and a
// figure); the phase timings and profiles here are this product's, chosen so that the desired
// position, velocity and acceleration (what the position law (27) reads through Xi_p) are
// continuous for all t.
//
// Phases, with T_g = ground_s, T_c = climb_s, T_h = hover_s, T_s = spin_up_s:
//   ground   [0, T_g):                 at rest at the take-off point (x0, y0, z0);
//   climb    [T_g, T_g + T_c):         z rises from z0 to `altitude` along the quintic
//                                      s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau in [0, 1]
//                                      (s' = s'' = 0 at both ends); x, y stay put;
//   hover    [.., + T_h):              at rest at (x0, y0, altitude);
//   spin-up  [.., + T_s):              on the circle through the take-off point, the angular
//                                      speed rises from 0 to Omega = speed/radius as Omega s(tau)
//                                      (so the angular acceleration is 0 at both ends), covering
//                                      the angle Omega T_s / 2;
//   circle   [T_g + T_c + T_h + T_s, inf): constant angular speed Omega, speed `speed`.
// Times before 0 give the ground state. Position, velocity and acceleration are continuous at
// every boundary; the jerk is continuous across the spin-up but jumps (bounded) at the ends of
// the climb, and the snap jumps (bounded) at the ends of both. Yaw is held at `yaw` throughout.
//
// The circle: centre (x_c, y_c) = (x0, y0) - radius (cos a0, sin a0) with a0 = start_angle, so
// the take-off point is on it; position (x_c, y_c) + radius (cos a, sin a), a = a0 at the start of
// the spin-up, increasing (counter-clockwise seen from above, z up) unless `clockwise`.
//
// A trajectory is an immutable description; evaluating it is a pure function of t.

#include <string>

namespace decotune {

/// Parameters of the section 6 trajectory. With the defaults the climb runs over [2, 8) s, the
/// spin-up over [10, 20) s, and the vehicle is on the circle (centre (-5, 0) m) from t = 20 s.
struct TakeoffCircleParams {
  double x0{0.0};           ///< take-off point (m)
  double y0{0.0};           ///< take-off point (m)
  double z0{0.0};           ///< ground altitude at the take-off point (m)
  double altitude{3.0};     ///< circle altitude (m), section 6
  double radius{5.0};       ///< circle radius (m), section 6
  double speed{1.0};        ///< speed on the circle (m/s), section 6; Omega = speed/radius
  double start_angle{0.0};  ///< a0: angle of the take-off point seen from the centre (rad)
  bool clockwise{false};    ///< direction of flight seen from above
  double yaw{0.0};          ///< psi_d, constant (rad); section 6 flies at psi_d = 0
  double ground_s{2.0};     ///< T_g: time at rest on the ground before lift-off (s)
  double climb_s{6.0};      ///< T_c: climb duration (s); peak climb rate 1.875 (altitude - z0)/T_c
  double hover_s{2.0};      ///< T_h: time at rest at altitude before the circle (s)
  /// T_s: spin-up duration (s); peak tangential acceleration 1.875 speed/T_s.
  double spin_up_s{10.0};

  /// Whether the trajectory is defined: every value finite; radius, climb_s and spin_up_s > 0;
  /// speed, ground_s and hover_s >= 0; altitude > z0 (the trajectory climbs).
  /// On failure writes the reason (naming the field) to *why when why != nullptr.
  [[nodiscard]] bool is_valid(std::string* why = nullptr) const;

  friend bool operator==(const TakeoffCircleParams&, const TakeoffCircleParams&) = default;
};

/// The desired state at one time: position and its first four derivatives (velocity,
/// acceleration, jerk, snap), and the yaw psi_d with its first two derivatives. The jerk and snap
/// are what the attitude set-points' first two derivatives need (the set-points follow the
/// acceleration).
struct DesiredState {
  double x{0.0}, y{0.0}, z{0.0};     ///< position (m)
  double vx{0.0}, vy{0.0}, vz{0.0};  ///< velocity (m/s)
  double ax{0.0}, ay{0.0}, az{0.0};  ///< acceleration (m/s^2)
  double jx{0.0}, jy{0.0}, jz{0.0};  ///< jerk (m/s^3), for the attitude feed-forward
  double sx{0.0}, sy{0.0}, sz{0.0};  ///< snap (m/s^4), for the attitude feed-forward
  double psi{0.0};                   ///< yaw (rad)
  double psi_dot{0.0};               ///< yaw rate (rad/s)
  double psi_ddot{0.0};              ///< yaw acceleration (rad/s^2)
  friend bool operator==(const DesiredState&, const DesiredState&) = default;
};

enum class TrajectoryPhase { kGround, kClimb, kHover, kSpinUp, kCircle };

/// The take-off, climb and circle trajectory described above.
class TakeoffCircleTrajectory {
 public:
  /// Precondition: params.is_valid(); throws std::invalid_argument otherwise.
  explicit TakeoffCircleTrajectory(const TakeoffCircleParams& params = {});

  [[nodiscard]] const TakeoffCircleParams& params() const noexcept { return params_; }

  /// The desired state at time t (s).
  [[nodiscard]] DesiredState at(double t) const noexcept;

  /// The phase that `at(t)` evaluates; each phase is closed at its start and open at its end.
  [[nodiscard]] TrajectoryPhase phase(double t) const noexcept;

  /// Phase boundaries (s): lift-off, top of climb, start of spin-up, on the circle.
  [[nodiscard]] double climb_start() const noexcept { return climb_start_; }
  [[nodiscard]] double climb_end() const noexcept { return climb_end_; }
  [[nodiscard]] double spin_up_start() const noexcept { return spin_up_start_; }
  [[nodiscard]] double circle_start() const noexcept { return circle_start_; }

  /// Centre of the circle (m) and its angular speed Omega = speed / radius (rad/s, >= 0).
  [[nodiscard]] double centre_x() const noexcept { return centre_x_; }
  [[nodiscard]] double centre_y() const noexcept { return centre_y_; }
  [[nodiscard]] double angular_speed() const noexcept { return omega_; }

 private:
  TakeoffCircleParams params_;
  double climb_start_;
  double climb_end_;
  double spin_up_start_;
  double circle_start_;
  double centre_x_;
  double centre_y_;
  double omega_;
};

}  // namespace decotune
