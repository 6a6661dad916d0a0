# decotune scenario: the uncertainty run of section 6 of the paper, the paper-flight scenario
# (same vehicle, trajectory and sensors; see there) with the section's drag coefficients and
# unmodelled forces added, which the uncertainty observers must estimate:
#   k_x = k_y = k_z = 0.01 N s/m, k_psi = k_theta = k_phi = 0.012 N s/rad,
#   Delta_x = 0.3 sin t + 0.2 cos 0.5t, Delta_y = 0.2 sin 0.5t + 0.5 cos t,
#   Delta_z = 0.4 sin 0.6t + 0.2 cos t (N), Delta_psi = Delta_theta = Delta_phi = 0.
# Each term is written as a sine: frequency_hz = omega / (2 pi), and phase_rad = pi/2 for a
# cosine (15 significant digits).
name: paper-uncertainty
description: "Section 6 flight with drag and unmodelled forces Delta_x, Delta_y, Delta_z; GPS with 10-20 m error"
plant: quadrotor
duration_s: 120             # (s)
plant_step_s: 0.001         # RK4 step of the plant (s)
settle_after_s: 30          # metrics cover t >= this (s): on the circle from t = 20 s
position_tolerance_m: 0.5   # band of |p_hat - p| for the settling time (m)
estimator_start: zero       # zero | measurement
vehicle:                    # Table I and the drag of section 6; the paper gives no rotor limit
  m: 2.01                   # mass (kg)
  g: 9.81                   # gravity acceleration (m/s^2)
  l: 0.2                    # rotor to centre of gravity (m)
  j_psi: 2.5                # moment of inertia, yaw (kg m^2)
  j_theta: 1.25             # moment of inertia, pitch (kg m^2)
  j_phi: 1.25               # moment of inertia, roll (kg m^2)
  b: 2.923e-3               # rotor force F_i = b w_i^2 (N s^2/rad^2)
  k: 5e-4                   # rotor torque Q_i = k w_i^2 (N m s^2/rad^2)
  f_max: 12.3238125         # largest force of one rotor (N): 2.5 m g / 4, thrust-to-weight 2.5
  k_x: 0.01                 # drag along x (N s/m)
  k_y: 0.01                 # drag along y (N s/m)
  k_z: 0.01                 # drag along z (N s/m)
  k_psi: 0.012              # yaw drag (N m s/rad)
  k_theta: 0.012            # pitch drag, times l (N s/rad)
  k_phi: 0.012              # roll drag, times l (N s/rad)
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
delta:                      # Delta of eq. (20): x, y, z (N); psi, theta, phi (N m)
  x:                        # 0.3 sin t + 0.2 cos 0.5t (N)
    - {type: sine, amplitude: 0.3, frequency_hz: 0.159154943091895}
    - {type: sine, amplitude: 0.2, frequency_hz: 0.0795774715459477, phase_rad: 1.5707963267949}
  y:                        # 0.2 sin 0.5t + 0.5 cos t (N)
    - {type: sine, amplitude: 0.2, frequency_hz: 0.0795774715459477}
    - {type: sine, amplitude: 0.5, frequency_hz: 0.159154943091895, phase_rad: 1.5707963267949}
  z:                        # 0.4 sin 0.6t + 0.2 cos t (N)
    - {type: sine, amplitude: 0.4, frequency_hz: 0.0954929658551372}
    - {type: sine, amplitude: 0.2, frequency_hz: 0.159154943091895, phase_rad: 1.5707963267949}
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
