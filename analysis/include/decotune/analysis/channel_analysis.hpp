#pragma once
// One channel analysed in full, as `decotune analyze` and the workbench show it: the
// quasi-linear models at the design amplitudes, the Bode data of every signal path, maps of
// natural frequency and damping over amplitude and alpha, the discrete-time chatter, and the
// rules.

#include <vector>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/pass_through.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"

namespace decotune::analysis {

struct AnalysisGrid {
  int bode_points{500};
  int map_amplitudes{200};  ///< log-spaced on [amplitude_min, amplitude_max]
  int map_alphas{50};       ///< midpoints of equal cells of (0, 1)
  double amplitude_min{1e-4};
  double amplitude_max{1e2};
};

/// A map over alpha (rows) and amplitude (columns): values[i][j] at alpha[i], amplitude[j].
struct Map2d {
  std::vector<std::vector<double>> values;
};

struct ChannelAnalysis {
  double corrector_amplitude;  ///< A_c1 the corrector model is evaluated at
  double observer_amplitude;   ///< A_o
  SecondOrder corrector;       ///< at A_c1, A_c2 balanced at w_c (corrector_at_amplitude)
  double corrector_velocity_amplitude;  ///< that A_c2 (m/s)
  SecondOrder observer;
  double corrector_bandwidth;           ///< -3 dB of y1 -> xh1 (rad/s)
  double observer_bandwidth;            ///< -3 dB of sigma -> xh4 (rad/s)
  std::vector<double> frequency_rad_s;  ///< the Bode grid
  Bode y1_to_xh1, y2_to_xh1, sigma_to_xh4, n2_to_xh4;
  std::vector<double> map_amplitude, map_alpha;
  Map2d corrector_omega_n, corrector_zeta, observer_omega_n, observer_zeta;
  ChatterBand chatter;           ///< the corrector's
  /// The periodic orbits of the corrector's velocity term at Ts (corrector_orbits; the same as
  /// chatter.orbits): fixed points (false equilibria), period-2 orbits and longer ones.
  std::vector<DiscreteOrbit> corrector_orbits;
  double observer_chatter_band;  ///< simulated peak-to-peak of xh3 - y2 at Ts (m/s)
  double observer_boundary;      ///< quasi-linear A_o below which the step is unstable
  std::vector<double> observer_spectral_radius;   ///< of the step, on map_amplitude
  std::vector<double> corrector_spectral_radius;  ///< of the step, on map_amplitude (A_c1)
  /// The scenario's noise in the estimates, at the operating point the scenario sets.
  CorrectorPassThrough corrector_pass_through;
  Prediction observer_pass_through;
  std::vector<Rule> rules;
};

/// Precondition: k1, k2, k3, k4 > 0 and both amplitudes > 0 (the quasi-linear models need them;
/// throws std::domain_error otherwise).
ChannelAnalysis analyze_channel(const ChannelEstimators& estimators, Channel channel,
                                Discretisation scheme, double ts, const DesignTolerances& tol,
                                const RuleContext& context, double corrector_amplitude,
                                double observer_amplitude, const AnalysisGrid& grid = {});

}  // namespace decotune::analysis
