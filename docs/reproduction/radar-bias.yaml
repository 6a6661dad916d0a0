# The paper preset on paper-flight at its nominal values with a Doppler radar biased by
# 0.005 m/s (a 0.5 % scale error at 1 m/s): the drift the corrector cannot see
# (docs/paper-reproduction.md).
name: paper-radar-bias
description: Section 6 parameters on paper-flight, radar bias 0.005 m/s
estimators:
  sample_period_s: 0.01
  discretisation: semi-implicit
  corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}
  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}
control: {kp1: 2.5, kp2: 4, ka1: 2.5, ka2: 4}
scenario:
  base: paper-flight-nominal.yaml
  sensors:
    radar:
      bias: 0.005
