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

# What `decotune tune` searches and how. Not in the paper, which prints its parameter values
# but no bounds, objective or search for choosing them: these are decotune's defaults
# (TuningSpec), written out so they can be edited; every key may be left out, and then has the
# value below.
tuning:
  # The free parameters, each tied across the six channels (channel: all) or on one channel
  # (x, y, z, psi, theta, phi); the control gains kp1, kp2, ka1, ka2 may be tuned too (channel
  # all). Bounds are in the quantity's unit (see estimators and control above); scale log
  # searches log(value) (both bounds > 0), linear the value itself. When given, this list
  # replaces the one below whole.
  parameters:
    - {name: k1, channel: all, lower: 0.01, upper: 1000, scale: log}
    - {name: k2, channel: all, lower: 0.01, upper: 1000, scale: log}
    - {name: k3, channel: all, lower: 0.01, upper: 1000, scale: log}
    - {name: k4, channel: all, lower: 0.01, upper: 1000, scale: log}
    - {name: alpha_c, channel: all, lower: 0.05, upper: 0.95, scale: linear}
    - {name: alpha_o, channel: all, lower: 0.05, upper: 0.95, scale: linear}
    - {name: eps_c, channel: all, lower: 0.05, upper: 0.99, scale: linear}
    - {name: eps_o, channel: all, lower: 0.05, upper: 0.99, scale: linear}

  # A run's cost is the sum of weight * metric over the scenario's metric window, each metric in
  # its SI unit (so a weight is per m, per s, ...); 0 leaves a metric out. The costs of the
  # seeds are then aggregated into one.
  objective:
    weights:
      position_rms: 1         # RMS of xh1 - x1 (m; a flight: the 3-D norm)
      position_max: 0         # max |xh1 - x1| (m)
      velocity_rms: 0         # RMS of xh2 - x2 (m/s)
      settling_time: 0        # position settling time (s; the run's length when unsettled)
      chatter: 0              # predicted chatter band of the discrete corrector at Ts (m/s)
      uncertainty_rms: 0.1    # RMS of xh4 - sigma (m/s^2; a flight: of delta_hat - delta, N)
      tracking_rms: 0         # RMS of |p - p_d| (m; flights only)
      control_effort: 0       # RMS of the torques |u_a| (N m; flights only)
    flight_weights:           # the same, for a closed-loop flight: the estimates are for flying
      position_rms: 1
      position_max: 0
      velocity_rms: 0
      settling_time: 0
      chatter: 0
      uncertainty_rms: 0.05   # 0.1 per m/s^2 of the 2 kg vehicle's acceleration
      tracking_rms: 1
      control_effort: 0
    aggregation: mean         # mean | worst | mean-plus-k-std | cvar
    k: 1                      # for mean-plus-k-std: mean + k std (dimensionless, >= 0)
    cvar_alpha: 0.25          # for cvar: the mean of the worst ceil(cvar_alpha n) costs, (0, 1]

  # Constraints besides the bounds. The error rules of `decotune check` (unstable or undefined
  # estimators) always hold; the others below are the user's own, at the design amplitudes of
  # `tolerances`, on every channel a free parameter touches. null: no such constraint.
  constraints:
    warnings: true                # hold the warning rules of `decotune check` too
    ignore: []                    # rule id prefixes left out, e.g. [corrector.filtering]
    min_corrector_damping: null   # zeta_c >= this (dimensionless)
    min_observer_damping: null    # zeta_o >= this (dimensionless)
    max_corrector_bandwidth: null # w_c <= this (rad/s)
    max_observer_bandwidth: null  # w_o <= this (rad/s)
    max_chatter: null             # predicted chatter band at Ts <= this (m/s)

  # Monte-Carlo seeds of the scenario's noise and errors.
  seeds:
    training: 8     # runs per cost evaluation (>= 1)
    validation: 8   # held-out runs the result is reported on (>= 0)
    base: 1         # both sets are derived from it, disjoint from each other

  # Scenarios besides the one tuned on. training: the cost is taken over them too, their costs
  # combined by aggregation (mean, or worst: good on every one of them); validation: the start
  # and the tuned set are compared on them after the search, and a tuned set worse anywhere is
  # said so. An entry is a scenario (built-in name or file) or {scenario: S, set: {path: value}}
  # with some of its uncertain numbers fixed. null: the default (training: none, but
  # paper-uncertainty for a flight without Delta; validation: paper-flight, or for a flight
  # gps-large-error and paper-flight).
  scenarios:
    aggregation: mean
    training: null
    validation: null

  # Open loop: tune the corrector and the observer as two independent sub-problems (the paper's
  # decoupling: neither's parameters move the other's metrics).
  decoupled: true

  # The NLopt search, per sub-problem. algorithm: cobyla, bobyqa, sbplx, nelder-mead (local);
  # direct-l, crs2, isres, esch, mlsl (global; mlsl runs local_algorithm from many points);
  # auglag (the augmented Lagrangian around local_algorithm). One that cannot take constraints
  # is wrapped in auglag when there are some.
  optimizer:
    algorithm: sbplx          # the search
    local_algorithm: sbplx    # of mlsl and auglag: cobyla | bobyqa | sbplx | nelder-mead
    max_evaluations: 300      # cost evaluations, over all starts (>= 1)
    max_time_s: 0             # wall time (s); 0 = no limit
    ftol_rel: 1e-4            # converged at this relative change of the cost; 0 = off
    xtol_rel: 1e-4            # converged at this relative change of the scaled parameters; 0 = off
    starts: 1                 # the preset's values, then starts - 1 uniform draws in the bounds

# The scenario this preset runs by default: a built-in name (or a scenario file's path) in
# `base`, then any scenario field to override, e.g. duration_s: 120.
scenario:
  base: gps-large-error
