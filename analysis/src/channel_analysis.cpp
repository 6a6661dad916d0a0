#include "decotune/analysis/channel_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace decotune::analysis {

ChannelAnalysis analyze_channel(const ChannelEstimators& e, Channel channel, Discretisation scheme,
                                double ts, const DesignTolerances& tol, const RuleContext& context,
                                double corrector_amplitude, double observer_amplitude,
                                const AnalysisGrid& grid) {
  if (!(e.corrector.k1 > 0 && e.corrector.k2 > 0 && e.observer.k3 > 0 && e.observer.k4 > 0)) {
    throw std::domain_error("the quasi-linear models need k1, k2, k3, k4 > 0");
  }
  ChannelAnalysis a;
  a.corrector_amplitude = corrector_amplitude;
  a.observer_amplitude = observer_amplitude;
  {
    const double w_c =
        corrector_quasi_linear(e.corrector, corrector_amplitude, 1.0).natural_frequency();
    const CorrectorBalance b = corrector_balance(e.corrector, corrector_amplitude, w_c);
    a.corrector = b.model;
    a.corrector_velocity_amplitude = b.a_c2;
  }
  a.observer = observer_quasi_linear(e.observer, observer_amplitude);
  a.corrector_bandwidth = low_pass_bandwidth(a.corrector);
  a.observer_bandwidth = low_pass_bandwidth(a.observer);

  // The grid spans every pole and bandwidth of both models by a factor of 100 either side (a
  // heavily damped corrector has a slow pole far below its natural frequency).
  std::vector<double> corners{a.corrector_bandwidth, a.observer_bandwidth};
  for (const SecondOrder& m : {a.corrector, a.observer}) {
    const double disc = m.a1 * m.a1 - 4.0 * m.a0;
    if (disc > 0.0) {
      const double fast = 0.5 * (m.a1 + std::sqrt(disc));
      corners.push_back(fast);
      corners.push_back(m.a0 / fast);  // the slow pole, without cancellation
    } else {
      corners.push_back(m.natural_frequency());
    }
  }
  const double w_lo = 1e-2 * *std::min_element(corners.begin(), corners.end());
  const double w_hi = 1e2 * *std::max_element(corners.begin(), corners.end());
  a.frequency_rad_s = log_grid(w_lo, w_hi, grid.bode_points);
  a.y1_to_xh1 = bode(position_to_estimate(a.corrector), a.frequency_rad_s);
  a.y2_to_xh1 = bode(velocity_to_estimate(a.corrector), a.frequency_rad_s);
  a.sigma_to_xh4 = bode(uncertainty_to_estimate(a.observer), a.frequency_rad_s);
  a.n2_to_xh4 = bode(noise_to_uncertainty_estimate(a.observer), a.frequency_rad_s);

  a.map_amplitude = log_grid(grid.amplitude_min, grid.amplitude_max, grid.map_amplitudes);
  for (int i = 0; i < grid.map_alphas; ++i) a.map_alpha.push_back((i + 0.5) / grid.map_alphas);
  for (double alpha : a.map_alpha) {
    CorrectorParams cp = e.corrector;
    cp.alpha_c = alpha;
    ObserverParams op = e.observer;
    op.alpha_o = alpha;
    auto& c_wn = a.corrector_omega_n.values.emplace_back();
    auto& c_z = a.corrector_zeta.values.emplace_back();
    auto& o_wn = a.observer_omega_n.values.emplace_back();
    auto& o_z = a.observer_zeta.values.emplace_back();
    for (double amplitude : a.map_amplitude) {
      const SecondOrder cm = corrector_at_amplitude(cp, amplitude);
      const SecondOrder om = observer_quasi_linear(op, amplitude);
      c_wn.push_back(cm.natural_frequency());
      c_z.push_back(cm.damping());
      o_wn.push_back(om.natural_frequency());
      o_z.push_back(om.damping());
    }
  }
  a.chatter = corrector_chatter(e.corrector, scheme, ts);
  a.corrector_orbits = a.chatter.orbits;
  a.observer_chatter_band = observer_chatter(e.observer, scheme, ts);
  a.observer_boundary = observer_quasi_linear_boundary(e.observer, scheme, ts);
  for (double amplitude : a.map_amplitude) {
    a.observer_spectral_radius.push_back(
        observer_spectral_radius(e.observer, scheme, ts, amplitude));
    a.corrector_spectral_radius.push_back(
        corrector_spectral_radius(e.corrector, scheme, ts, amplitude));
  }
  a.corrector_pass_through =
      analysis::corrector_pass_through(e.corrector, scheme, ts, context, tol.corrector_amplitude);
  a.observer_pass_through =
      analysis::observer_pass_through(e.observer, ts, context, tol.observer_amplitude);
  const DiscreteFigures discrete{&a.chatter, a.observer_chatter_band, a.observer_boundary,
                                 &a.corrector_pass_through, &a.observer_pass_through};
  a.rules = check_channel(e, channel, scheme, ts, tol, context, &discrete);
  return a;
}

}  // namespace decotune::analysis
