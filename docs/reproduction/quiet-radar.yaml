# The paper preset on paper-uncertainty with a noise-free radar: what the observer does when the
# velocity it differentiates is exact (docs/paper-reproduction.md).
name: paper-quiet-radar
description: Section 6 parameters on paper-uncertainty, radar without noise
estimators:
  sample_period_s: 0.01
  discretisation: semi-implicit
  corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}
  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}
control: {kp1: 2.5, kp2: 4, ka1: 2.5, ka2: 4}
scenario:
  base: paper-uncertainty
  sensors:
    radar:
      noise: {type: none}
