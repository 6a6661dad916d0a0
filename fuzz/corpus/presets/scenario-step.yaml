# decotune scenario: step responses of the estimators on the uncertain double integrator of
# eq. (11). The vehicle starts at rest; the uncertainty sigma steps up at 2 s and back down at
# 6 s (a 1.5 m/s^2 pulse the observer must follow), and the position measurement's large error d
# steps by 2 m at 10 s (which the corrector must reject). Sensors are fast and nearly clean.
name: step
description: Uncertainty pulse and a 2 m step in the position measurement error, clean sensors
plant: double-integrator
channel: x                  # whose estimator parameters run on this plant
duration_s: 20              # (s)
plant_step_s: 0.001         # RK4 step of the plant (s)
settle_after_s: 1           # metrics cover t >= this (s)
position_tolerance_m: 0.05  # band of |xh1 - x1| for the settling time (m)
uncertainty_tolerance: 0.05 # band of |xh4 - sigma| for the settling time (m/s^2)
initial_state:
  x1_m: 0                   # (m)
  x2_m_per_s: 0             # (m/s)
estimator_start: zero       # zero | measurement
known_input: []             # h(t) (m/s^2): none
uncertainty:                # sigma(t) (m/s^2)
  - {type: step, time_s: 2, value: 1.5}
  - {type: step, time_s: 6, value: -1.5}
measurement_error:          # d(t) (m), clamped to +-bound_m (L_d)
  bound_m: 2
  components:
    - {type: step, time_s: 10, value: 2}
position_sensor:            # y1 = x1 + d + n1 (m)
  rate_hz: 100
  noise: {type: gaussian, std: 0.01}
velocity_sensor:            # y2 = x2 + n2 (m/s)
  rate_hz: 100
  noise: {type: gaussian, std: 0.001}
