# decotune scenario: one horizontal axis of the paper's section 6 flight as an open-loop
# uncertain double integrator (eq. 11). The vehicle runs the x-projection of the 5 m circle at
# 1 m/s (x1 = 5 sin(0.2 t), so the known input is h = -0.2 sin(0.2 t) m/s^2); the uncertainty
# sigma is Delta_x / m of section 6 (0.3 sin t + 0.2 cos 0.5t N over m = 2.01 kg) plus
# band-limited gusts. A low-cost GPS gives position with a 10-20 m error (Gauss-Markov bias,
# jumps, noise), intermittently, the last valid reading held; a 24 GHz Doppler radar gives
# velocity with heavy-tailed noise and a small bias.
#
# The numbers a user does not know exactly are distributions (docs/presets.md, "Uncertain
# numbers"): each Monte-Carlo seed draws its own radar bias, initial state, noise levels, GPS
# error statistics and uncertainty amplitudes, so the training and held-out seeds differ in
# everything that is uncertain. Each `nominal:` is the number described above: the value check
# and analyze read and analyze --verify simulates. The ranges are decotune's assumptions, not
# the paper's.
name: gps-large-error
description: Circle axis at 1 m/s, GPS with 10-20 m error and dropouts, Doppler radar velocity
plant: double-integrator
channel: x
duration_s: 60              # (s)
plant_step_s: 0.001         # RK4 step of the plant (s)
settle_after_s: 10          # metrics cover t >= this (s)
position_tolerance_m: 0.5   # band of |xh1 - x1| for the settling time (m)
uncertainty_tolerance: 0.1  # band of |xh4 - sigma| for the settling time (m/s^2)
initial_state:
  x1_m: {uniform: [-0.5, 0.5], nominal: 0}        # start within 0.5 m of the circle's x (m)
  x2_m_per_s: {uniform: [0.9, 1.1], nominal: 1}   # speed on the circle within 10 % (m/s)
estimator_start: zero
known_input:                # h(t) (m/s^2): the circle's x acceleration
  - {type: sine, amplitude: 0.2, frequency_hz: 0.0318309886183791, phase_rad: 3.14159265358979}
uncertainty:                # sigma(t) (m/s^2)
  - {type: sine, amplitude: {uniform: [0.1, 0.2], nominal: 0.149253731343284}, frequency_hz: 0.159154943091895}
  - {type: sine, amplitude: {uniform: [0.05, 0.15], nominal: 0.0995024875621891}, frequency_hz: 0.0795774715459477, phase_rad: 1.5707963267949}
  - {type: random, rms: {uniform: [0.02, 0.08], nominal: 0.05}, bandwidth_hz: 0.5, count: 16}
measurement_error:          # d(t) (m), clamped to +-bound_m (L_d)
  bound_m: 20
  components:
    - {type: gauss-markov, std: {uniform: [5, 11], nominal: 8}, tau_s: {log-uniform: [30, 120], nominal: 60}}
    - {type: jumps, rate_hz: {uniform: [0.01, 0.05], nominal: 0.03}, amplitude: {uniform: [5, 15], nominal: 10}}
position_sensor:            # GPS: y1 = x1 + d + n1 (m)
  rate_hz: 5
  noise: {type: gaussian, std: {uniform: [1, 2], nominal: 1.5}}
  dropout: {probability: 0.02, mean_duration_s: 2}
velocity_sensor:            # Doppler radar: y2 = x2 + bias + n2 (m/s)
  rate_hz: 50
  bias: {uniform: [-0.005, 0.005], nominal: 0.005}   # the datasheet's +-0.005 m/s, unknown in sign
  noise: {type: laplace, std: {uniform: [0.03, 0.07], nominal: 0.05}}
baseline:                   # a GPS/radar Kalman filter on the same readings, for comparison
  position_std: 10          # assumed std of y1 - x1 (m): GPS noise and its large error
  velocity_std: 0.05        # assumed std of the radar reading (m/s)
  acceleration_std: 0.3     # unknown acceleration sigma as white noise (m/s^2)
  estimate_velocity_bias: true
  velocity_bias_walk: 0.001 # (m/s per sqrt(s))
