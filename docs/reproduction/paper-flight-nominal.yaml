# The built-in paper-flight at its nominal values: every number it gives as a distribution
# (mass, drag, radar bias, noise levels, GPS and IMU error statistics; docs/presets.md) fixed at
# the section 6 value that is its nominal, so that each seed flies the paper's experiment and
# only the noise and the errors' realisations differ from seed to seed. docs/reproduction/
# reproduce.sh flies it for the tables and plots of docs/paper-reproduction.md.
#
# decotune scenario: the flight experiment of section 6 of the paper, in closed loop. The
# quadrotor of eqs. (20)-(21) with the parameters of Table I takes off, climbs to 3 m and flies
# a circle of radius 5 m at 1 m/s, under the position law (27) and the attitude law (29) run on
# the estimates of one signal corrector (eq. 13) and one uncertainty observer (eq. 14) per
# channel. No drag and no Delta: what the estimators must reject here is the sensing. A
# low-cost GPS gives position with a 10-20 m error (Gauss-Markov bias, jumps, noise),
# intermittently, the last valid reading held; a 24 GHz Doppler radar gives velocity; the
# attitude comes from an accelerometer and magnetometer, with a slow error of a few degrees,
# and the rates from a gyro. The paper prints the trajectory in one sentence: the phase
# timings below are decotune's (docs/presets.md).
name: paper-flight-nominal
description: "paper-flight at its nominal values: section 6 flight with the paper's numbers fixed"
plant: quadrotor
duration_s: 120             # (s)
plant_step_s: 0.001         # RK4 step of the plant (s)
settle_after_s: 30          # metrics cover t >= this (s): on the circle from t = 20 s
position_tolerance_m: 0.5   # band of |p_hat - p| for the settling time (m)
estimator_start: zero       # zero | measurement
vehicle:                    # Table I; the paper gives no rotor limit and flies without drag
  m: 2.01                   # mass (kg)
  g: 9.81                   # gravity acceleration (m/s^2)
  l: 0.2                    # rotor to centre of gravity (m)
  j_psi: 2.5                # moment of inertia, yaw (kg m^2)
  j_theta: 1.25             # moment of inertia, pitch (kg m^2)
  j_phi: 1.25               # moment of inertia, roll (kg m^2)
  b: 2.923e-3               # rotor force F_i = b w_i^2 (N s^2/rad^2)
  k: 5e-4                   # rotor torque Q_i = k w_i^2 (N m s^2/rad^2)
  f_max: 12.3238125         # largest force of one rotor (N): 2.5 m g / 4, thrust-to-weight 2.5
  k_x: 0                    # drag along x (N s/m)
  k_y: 0                    # drag along y (N s/m)
  k_z: 0                    # drag along z (N s/m)
  k_psi: 0                  # yaw drag (N m s/rad)
  k_theta: 0                # pitch drag, times l (N s/rad)
  k_phi: 0                  # roll drag, times l (N s/rad)
trajectory:                 # take-off, climb, circle (section 6)
  x0: 0                     # take-off point (m)
  y0: 0                     # take-off point (m)
  z0: 0                     # ground altitude at take-off (m)
  altitude: 3               # circle altitude (m)
  radius: 5                 # circle radius (m)
  speed: 1                  # speed on the circle (m/s)
  start_angle: 0            # take-off point seen from the circle's centre (rad)
  yaw: 0                    # psi_d, held (rad)
  ground_s: 2               # at rest before lift-off (s)
  climb_s: 6                # climb duration (s)
  hover_s: 2                # at rest at altitude before the circle (s)
  spin_up_s: 10             # speed-up onto the circle (s)
  clockwise: false          # seen from above
delta:                      # Delta of eq. (20): x, y, z (N); psi, theta, phi (N m): none
  x: []
  y: []
  z: []
  psi: []
  theta: []
  phi: []
sensors:
  gps:                      # GPS: y1 = p + d + n1 (m), one receiver for x, y, z
    rate_hz: 5
    noise: {type: gaussian, std: 1.5}
    dropout: {probability: 0.02, mean_duration_s: 2}
  gps_error:                # d(t) (m) per axis, clamped to +-bound_m (L_d)
    bound_m: 20
    components:
      - {type: gauss-markov, std: 8, tau_s: 60}
      - {type: jumps, rate_hz: 0.03, amplitude: 10}
  radar:                    # Doppler radar: y2 = p' + bias + n2 (m/s)
    rate_hz: 50
    bias: 0
    noise: {type: laplace, std: 0.05}
  imu:                      # attitude from accelerometer and magnetometer (rad)
    rate_hz: 100
    noise: {type: gaussian, std: 0.02}
  imu_error:                # its large error per angle (rad; the key is bound_m all the same)
    bound_m: 0.2
    components:
      - {type: gauss-markov, std: 0.05, tau_s: 30}
  imu_acceleration_coupling: 1  # 1: a raw accelerometer's tilt, 0: the true tilt
  gyro:                     # rates (rad/s)
    rate_hz: 100
    noise: {type: gaussian, std: 0.002}
baseline:                   # a GPS/radar Kalman filter per axis on the same readings
  position_std: 10          # assumed std of y1 - p (m): GPS noise and its large error
  velocity_std: 0.05        # assumed std of the radar reading (m/s)
  acceleration_std: 0.3     # unknown acceleration as white noise (m/s^2)
  estimate_velocity_bias: true
  velocity_bias_walk: 0.001 # (m/s per sqrt(s))
