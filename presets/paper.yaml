# decotune preset: the parameters of section 6 of X. Wang, "Signal corrector and decoupling
# estimations for UAV control" (the UAV flight experiment), for every channel.
#
# Units: a channel's position is in m (x, y, z) or rad (psi, theta, phi), time in s.
# Every value below that the paper prints is quoted with its place in the paper.
name: paper
description: Section 6 of the paper - corrector, observer and control gains of the UAV experiment

estimators:
  # Ts, the period at which flight code runs the discrete-time estimators (s). The paper does
  # not print it; 100 Hz is what its 16 MHz Arduino Mega 2560 can run for six channels.
  sample_period_s: 0.01
  # How the continuous estimators are discretised: forward-euler | rk4 | semi-implicit.
  # Not in the paper (it gives the continuous-time eqs. 13 and 14 only).
  discretisation: semi-implicit

  # Signal corrector, eq. (13). Section 6: "k_{1,i} = 1, k_{2,i} = 30, 1/eps_{c,i} = 1.2,
  # alpha_{c,i} = 0.1, i = 1, 2, 3", for the three position channels. The paper gives no other
  # values, so decotune uses these for the attitude channels psi, theta, phi as well.
  # Units (position in m; rad for the attitude channels): k1 in m^(1-rho)/s^2 with
  # rho = alpha_c/(2 - alpha_c), k2 in m^(1-alpha_c) s^(alpha_c-2).
  corrector:
    k1: 1            # position-error gain (m^(1-rho)/s^2)
    k2: 30           # velocity-error gain (m^(1-alpha_c) s^(alpha_c-2))
    alpha_c: 0.1     # fractional exponent (dimensionless)
    inv_eps_c: 1.2   # 1/eps_c; eps_c itself may be given instead (dimensionless)

  # Uncertainty observer, eq. (14). Section 6: "k_{3,i} = 20, k_{4,i} = 4, 1/eps = 1.1,
  # alpha_{o,i} = 0.6, i = 1, 2, 3" (the paper prints "1/eps_{c,i} = 1.1", a misprint for
  # eps_o); used for the attitude channels too, as above.
  observer:
    k3: 20           # uncertainty-estimate gain (m^(1-alpha_o) s^(alpha_o-3))
    k4: 4            # velocity-error gain (m^((1-alpha_o)/2) s^((alpha_o-3)/2))
    alpha_o: 0.6     # fractional exponent (dimensionless)
    inv_eps_o: 1.1   # 1/eps_o (dimensionless)

  # Per-channel overrides of the values above: channels: {psi: {corrector: {k1: 0.5}}}.
  # None: the paper gives one set.
  channels: {}

# Gains of the position law (27) and attitude law (29). Section 6: "k_p1 = 2.5, k_p2 = 4,
# k_a1 = 2.5, k_a2 = 4".
control:
  kp1: 2.5   # position error gain (1/s^2)
  kp2: 4     # velocity error gain (1/s)
  ka1: 2.5   # attitude error gain (1/s^2)
  ka2: 4     # attitude rate error gain (1/s)

# What `decotune check` holds the set to, beside the paper's rules of section 4.3. Not in the
# paper: these are decotune's defaults, written out so they can be edited.
tolerances:
  corrector_amplitude: 1      # amplitude of xh1 - y1 the corrector is judged at (m)
  observer_amplitude: 0.1     # amplitude of xh3 - y2 the observer is judged at (m/s)
  sensing_error_max: 5        # largest sensing-error effect delta_c of eq. (62)
  position_noise_max: 0.1     # largest RMS of position noise passed to xh1 (m)
  uncertainty_noise_max: 0.1  # largest RMS of velocity noise passed to xh4 (m/s^2)
  chatter_max: 0.01           # largest predicted chatter band of xh2 - y2 at Ts (m/s)

# The scenario this preset runs by default: a built-in name (or a scenario file's path) in
# `base`, then any scenario field to override, e.g. duration_s: 120.
scenario:
  base: gps-large-error
