#pragma once
// What the workbench (the `decotune-gui` window) and `decotune plot` show, computed without Qt:
// one channel of a parameter set simulated on an open-loop scenario and analysed, and the
// figures made from that, as plain data. Widgets and renderers draw these figures; they compute
// nothing themselves.
//
// The work comes in two stages so that an edit redraws quickly: compute_live() (the simulation,
// the quasi-linear analysis at the design amplitudes, the rules of every channel) and
// compute_extended() (describing-function identification by simulation, the chatter sweep over
// Ts, and every prediction measured on the estimator, analysis::verify_channel), which takes
// longer and may be cancelled.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "decotune/analysis/channel_analysis.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/analysis/verification.hpp"
#include "decotune/engine/parameters.hpp"
#include "decotune/engine/scenario.hpp"
#include "decotune/engine/simulator.hpp"

namespace decotune::workbench {

/// What to compute: a parameter set on an open-loop scenario, one channel analysed.
struct Request {
  EstimatorSet estimators;
  DesignTolerances tolerances;
  /// Its channel is the one simulated and analysed.
  DoubleIntegratorScenario scenario;
  std::uint64_t seed{1};
  /// Amplitudes of the Bode plots' quasi-linear models: A_c1 (m or rad) and A_o (m/s or rad/s).
  double corrector_amplitude{1.0};
  double observer_amplitude{0.1};
  /// Frequencies of the describing-function identification (log-spaced, rad/s) and Ts values
  /// of the chatter sweep (log-spaced around the set's Ts, 1/10 to 10 times it).
  int identification_points{12};
  int chatter_points{24};
  friend bool operator==(const Request&, const Request&) = default;
};

/// At most this many simulation events (simulation_events()) per compute_live: about a second
/// of one core. A longer run is refused with a message; `decotune simulate` runs it.
inline constexpr double kMaxLiveEvents = 1e7;
/// At most this many trace samples: a longer run's trace keeps every n-th estimator sample (the
/// metrics still cover every sample).
inline constexpr std::size_t kMaxTraceSamples = 20000;
/// An identification point whose run would take more steps than this is left out of
/// compute_extended (a low frequency at a short Ts).
inline constexpr double kMaxIdentificationSteps = 2e6;

/// The simulated time response, one entry per kept estimator sample (vectors of equal length).
struct Trace {
  std::vector<double> t;
  std::vector<double> x1, y1, xh1, kf1;  ///< position: truth, reading, estimate, Kalman (or NaN)
  std::vector<double> x2, y2, xh2, kf2;  ///< velocity likewise
  std::vector<double> sigma, xh4;        ///< uncertainty and its estimate
};

/// The fast stage.
struct LiveResult {
  Channel channel{Channel::kX};  ///< the scenario's: the one simulated and analysed
  SimulationResult simulation;
  Trace trace;
  analysis::ChannelAnalysis analysis;  ///< the scenario's channel at the request's amplitudes
  analysis::CheckReport check;         ///< every channel's rules, at the tolerances' amplitudes
  /// Natural frequency (rad/s) and damping of both quasi-linear models at the set's own alpha,
  /// over analysis.map_amplitude (A_c1 for the corrector, A_o for the observer).
  std::vector<double> corrector_omega_n, corrector_zeta, observer_omega_n, observer_zeta;
};

/// One frequency of the describing-function comparison: the discrete estimator, stepped by the
/// set's own scheme at its Ts, driven by a sinusoid (analysis::identify_*), against its
/// quasi-linear model evaluated at the error amplitudes that simulation measured (so the
/// comparison shows the describing-function approximation and what the scheme adds at Ts,
/// such as RK4's chatter lifting the corrector's gain, not a fixed-point search).
struct IdentificationPoint {
  double frequency_rad_s;
  double error_amplitude;  ///< measured A_c1 (corrector) or A_o (observer)
  double predicted_gain_db, identified_gain_db;
  double predicted_phase_deg, identified_phase_deg;
};

/// The chatter band of the corrector's velocity error (m/s) against the sample period.
struct ChatterSweep {
  std::vector<double> ts;
  std::vector<double> predicted;     ///< period-2 orbit (NaN where the scheme has none)
  std::vector<double> quasi_linear;  ///< describing-function boundary
  std::vector<double> simulated;     ///< measured on the discrete corrector
  double design_ts{0.0};             ///< the set's Ts, where the sweep is centred (s)
  double chatter_max{0.0};           ///< the tolerance the corrector.chatter rule holds it to
};

/// The slow stage.
struct ExtendedResult {
  /// y1 -> xh1 of the corrector driven with amplitude corrector_amplitude, and y2 -> xh4 of the
  /// observer (that path's identified gain is sigma -> xh4's with the derivative: b0 s / den).
  std::vector<IdentificationPoint> corrector, observer;
  ChatterSweep chatter;
  /// Every prediction of the analysis beside its measurement on the scenario's channel
  /// (analysis::verify_channel at the request's tolerances, on its scenario).
  analysis::Verification verification;
};

/// The rules of a channel depend on its estimators, the scheme, Ts, the tolerances, the
/// scenario's rule context and whether the scenario's rules apply to the channel (its kind,
/// angular or position, against the scenario's channel) alone, so a channel nobody edited keeps its rules from the last
/// computation. Holds the latest entry per distinct key (at most 12). Not thread-safe: one per
/// worker.
class RuleCache {
 public:
  struct Entry;
  RuleCache();
  ~RuleCache();
  RuleCache(const RuleCache&) = delete;
  RuleCache& operator=(const RuleCache&) = delete;
  /// The rules of `estimators` as channel `channel` (from the cache or computed).
  std::vector<analysis::Rule> rules(const ChannelEstimators& estimators, Channel channel,
                                    Discretisation scheme, double ts,
                                    const DesignTolerances& tolerances,
                                    const analysis::RuleContext& context);
  /// Records rules computed elsewhere (analyze_channel's, for `channel`) for the same key.
  void store(const ChannelEstimators& estimators, Channel channel, Discretisation scheme, double ts,
             const DesignTolerances& tolerances, const analysis::RuleContext& context,
             const std::vector<analysis::Rule>& rules);
  [[nodiscard]] int hits() const noexcept { return hits_; }

 private:
  std::vector<Entry> entries_;
  int hits_{0};
};

/// Throws std::invalid_argument when the request cannot be computed (the message says why).
/// `cache`, when given, saves recomputing the rules of unchanged channels; the result is the
/// same with or without it.
LiveResult compute_live(const Request& request, RuleCache* cache = nullptr);
/// Returns nullopt when `cancel` became true before it finished.
std::optional<ExtendedResult> compute_extended(const Request& request,
                                               const std::atomic<bool>* cancel = nullptr);

// ---------------------------------------------------------------------------------------------
// Figures

enum class CurveStyle { kLine, kSteps, kDots };

/// One curve in the data's units; x and y have equal length; NaN breaks the curve.
struct Curve {
  std::string label;
  std::vector<double> x, y;
  CurveStyle style{CurveStyle::kLine};
  /// Drawn dashed: the compared set's curve in an overlay.
  bool compared{false};
};

struct Figure {
  std::string id;  ///< one of figure_ids()
  std::string title, x_label, y_label;
  bool log_x{false}, log_y{false};
  std::vector<Curve> curves;
};

/// Every figure, in display order: "time-response", "estimate-errors", "uncertainty",
/// "bode-magnitude", "bode-phase", "natural-frequency", "damping",
/// "describing-function-corrector", "describing-function-observer", "chatter".
const std::vector<std::string>& figure_ids();
/// Whether a figure needs the extended stage (the describing-function figures and "chatter").
bool needs_extended(std::string_view id);

/// The figure `id` of a result; `extended` may be null (the figure then has no curves when it
/// needs it). Throws std::invalid_argument for an unknown id.
Figure make_figure(std::string_view id, const LiveResult& live, const ExtendedResult* extended);

/// `primary` with the curves of `other` added, marked compared and labelled "<label> (<tag>)";
/// the primary's curves get " (<primary_tag>)" when primary_tag is not empty.
Figure overlay(Figure primary, const Figure& other, std::string_view primary_tag,
               std::string_view tag);

}  // namespace decotune::workbench
