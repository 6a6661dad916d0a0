#include "decotune/workbench/workbench.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/identification.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/number_format.hpp"

namespace decotune::workbench {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double db(std::complex<double> g) { return 20.0 * std::log10(std::abs(g)); }
double degrees(std::complex<double> g) { return std::arg(g) * 180.0 / std::numbers::pi; }

/// Steps of one identification at w (the 30 settling and 10 measured periods of identify_*).
double identification_steps(double w, double ts) {
  return 40.0 * 2.0 * std::numbers::pi / (w * ts);
}

/// Log-spaced frequencies around a model's natural frequency, a decade either side, kept below
/// a third of the Nyquist frequency (the identification holds its input over each step).
std::vector<double> identification_grid(double omega_n, double ts, int points) {
  const double nyquist = std::numbers::pi / ts;
  const double hi = std::min(10.0 * omega_n, nyquist / 3.0);
  const double lo = std::min(0.1 * omega_n, hi / 100.0);
  return analysis::log_grid(lo, hi, std::max(points, 2));
}

const ChannelEstimators& channel_of(const Request& r) { return r.estimators[r.scenario.channel]; }

/// 6 significant digits, shortest form ("1", "0.05", "1e-05").
std::string short_number(double v) {
  char buf[32];
  decotune::c_snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

bool same_context(const analysis::RuleContext& a, const analysis::RuleContext& b) {
  return a.scenario_channel == b.scenario_channel && a.l_d == b.l_d && a.l_p == b.l_p && a.position_noise_std == b.position_noise_std &&
         a.position_rate_hz == b.position_rate_hz && a.velocity_noise_std == b.velocity_noise_std &&
         a.velocity_rate_hz == b.velocity_rate_hz;
}

}  // namespace

struct RuleCache::Entry {
  ChannelEstimators estimators;
  Discretisation scheme;
  double ts;
  DesignTolerances tolerances;
  analysis::RuleContext context;
  bool scenario_rules{true};  // analysis::scenario_rules_apply for the channel they came from
  std::vector<analysis::Rule> rules;
  [[nodiscard]] bool matches(const ChannelEstimators& e, Channel channel, Discretisation s,
                             double t, const DesignTolerances& tol,
                             const analysis::RuleContext& ctx) const {
    return estimators == e && scheme == s && ts == t && tolerances == tol &&
           same_context(context, ctx) &&
           scenario_rules == analysis::scenario_rules_apply(channel, ctx);
  }
};

RuleCache::RuleCache() = default;
RuleCache::~RuleCache() = default;

std::vector<analysis::Rule> RuleCache::rules(const ChannelEstimators& e, Channel channel,
                                             Discretisation scheme, double ts,
                                             const DesignTolerances& tol,
                                             const analysis::RuleContext& ctx) {
  auto it = std::find_if(entries_.begin(), entries_.end(),
                         [&](const Entry& x) { return x.matches(e, channel, scheme, ts, tol, ctx); });
  std::vector<analysis::Rule> rules;
  if (it != entries_.end()) {
    ++hits_;
    rules = it->rules;
  } else {
    rules = analysis::check_channel(e, channel, scheme, ts, tol, ctx);
    store(e, channel, scheme, ts, tol, ctx, rules);
  }
  for (analysis::Rule& r : rules) r.channel = channel;  // the rules differ in this label only
  return rules;
}

void RuleCache::store(const ChannelEstimators& e, Channel channel, Discretisation scheme,
                      double ts, const DesignTolerances& tol, const analysis::RuleContext& ctx,
                      const std::vector<analysis::Rule>& rules) {
  std::erase_if(entries_,
                [&](const Entry& x) { return x.matches(e, channel, scheme, ts, tol, ctx); });
  constexpr std::size_t kMaxEntries = 12;
  if (entries_.size() == kMaxEntries) entries_.erase(entries_.begin());
  entries_.push_back(
      {e, scheme, ts, tol, ctx, analysis::scenario_rules_apply(channel, ctx), rules});
}

LiveResult compute_live(const Request& request, RuleCache* cache) {
  const ChannelEstimators& e = channel_of(request);
  if (!(request.corrector_amplitude > 0.0 && std::isfinite(request.corrector_amplitude))) {
    throw std::invalid_argument("corrector amplitude: expected a finite number > 0");
  }
  if (!(request.observer_amplitude > 0.0 && std::isfinite(request.observer_amplitude))) {
    throw std::invalid_argument("observer amplitude: expected a finite number > 0");
  }
  // An edit recomputes the whole run: refuse one that would keep the worker busy for more than
  // a few seconds (docs/gui.md), rather than leave the window waiting on it.
  std::string why;
  if (!is_valid(request.scenario, &why)) throw std::invalid_argument(why);
  const double ts = request.estimators.sample_period_s;
  if (!(ts > 0.0 && std::isfinite(ts))) {
    throw std::invalid_argument("sample_period_s: expected a finite number > 0");
  }
  const double events = simulation_events(request.scenario, ts, request.scenario.duration_s);
  if (!(events <= kMaxLiveEvents)) {
    throw std::invalid_argument(
        "sample_period_s: " + short_number(ts) + " s on a " +
        short_number(request.scenario.duration_s) + " s scenario asks for " + short_number(events) +
        " simulation events; the workbench computes at most " + short_number(kMaxLiveEvents) +
        " per edit (lengthen Ts or shorten the scenario, or run decotune simulate)");
  }
  LiveResult live;
  live.channel = request.scenario.channel;
  SimulationOptions options;
  options.seed = request.seed;
  // The figures need no more points than a screen has pixels; the metrics use every sample.
  const double samples = std::floor(request.scenario.duration_s / ts) + 1.0;
  options.trace_decimation =
      static_cast<int>(std::max(1.0, std::ceil(samples / static_cast<double>(kMaxTraceSamples))));
  Trace& tr = live.trace;
  options.trace = [&tr](const TraceSample& s) {
    tr.t.push_back(s.t);
    tr.x1.push_back(s.x1);
    tr.y1.push_back(s.y1);
    tr.xh1.push_back(s.xh1);
    tr.kf1.push_back(s.kf1);
    tr.x2.push_back(s.x2);
    tr.y2.push_back(s.y2);
    tr.xh2.push_back(s.xh2);
    tr.kf2.push_back(s.kf2);
    tr.sigma.push_back(s.sigma);
    tr.xh4.push_back(s.xh4);
  };
  live.simulation = simulate(request.scenario, request.estimators, options);

  const analysis::RuleContext context = analysis::rule_context(request.scenario);
  analysis::AnalysisGrid grid;
  grid.map_alphas = 0;  // the maps over alpha are not drawn; the set's own alpha is, below
  try {
    live.analysis =
        analysis::analyze_channel(e, request.scenario.channel, request.estimators.discretisation,
                                  request.estimators.sample_period_s, request.tolerances, context,
                                  request.corrector_amplitude, request.observer_amplitude, grid);
  } catch (const std::domain_error& err) {
    throw std::invalid_argument(err.what());
  }
  for (double a : live.analysis.map_amplitude) {
    const analysis::SecondOrder c = analysis::corrector_at_amplitude(e.corrector, a);
    const analysis::SecondOrder o = analysis::observer_quasi_linear(e.observer, a);
    live.corrector_omega_n.push_back(c.natural_frequency());
    live.corrector_zeta.push_back(c.damping());
    live.observer_omega_n.push_back(o.natural_frequency());
    live.observer_zeta.push_back(o.damping());
  }
  // Every channel's rules, as analysis::check() gives them (the target-free rules), with the
  // analysed channel's taken from its analysis and unchanged or identical channels' reused.
  RuleCache local;
  RuleCache& rc = cache ? *cache : local;
  const EstimatorSet& set = request.estimators;
  rc.store(e, request.scenario.channel, set.discretisation, set.sample_period_s,
           request.tolerances, context, live.analysis.rules);
  for (Channel ch : kAllChannels) {
    const auto rules =
        rc.rules(set[ch], ch, set.discretisation, set.sample_period_s, request.tolerances, context);
    live.check.rules.insert(live.check.rules.end(), rules.begin(), rules.end());
    live.check.exponents.push_back(analysis::existence_exponents(set[ch], ch));
    if (auto l = analysis::left_out_rules(ch, context)) live.check.left_out.push_back(std::move(*l));
  }
  return live;
}

std::optional<ExtendedResult> compute_extended(const Request& request,
                                               const std::atomic<bool>* cancel) {
  const ChannelEstimators& e = channel_of(request);
  const double ts = request.estimators.sample_period_s;
  const Discretisation scheme = request.estimators.discretisation;
  const auto cancelled = [cancel] { return cancel && cancel->load(std::memory_order_relaxed); };
  ExtendedResult x;

  const double a_c = request.corrector_amplitude;
  const double a_o = request.observer_amplitude;
  const double wc = analysis::corrector_at_amplitude(e.corrector, a_c).natural_frequency();
  for (double w : identification_grid(wc, ts, request.identification_points)) {
    if (cancelled()) return std::nullopt;
    if (identification_steps(w, ts) > kMaxIdentificationSteps) continue;
    const auto m = analysis::identify_corrector(e.corrector, a_c, w, ts, scheme);
    // y2 = 0, so A_c2 = |xh2| = w |xh1|.
    const double a_c2 = w * std::abs(m.gain) * a_c;
    const std::complex<double> p =
        m.error_amplitude > 0.0 && a_c2 > 0.0
            ? analysis::position_to_estimate(
                  analysis::corrector_quasi_linear(e.corrector, m.error_amplitude, a_c2))
                  .at(w)
            : std::complex<double>(kNaN, kNaN);
    x.corrector.push_back({w, m.error_amplitude, db(p), db(m.gain), degrees(p), degrees(m.gain)});
  }
  const double wo = analysis::observer_quasi_linear(e.observer, a_o).natural_frequency();
  for (double w : identification_grid(wo, ts, request.identification_points)) {
    if (cancelled()) return std::nullopt;
    if (identification_steps(w, ts) > kMaxIdentificationSteps) continue;
    const auto m = analysis::identify_observer(e.observer, a_o, w, ts, scheme);
    const std::complex<double> p =
        m.error_amplitude > 0.0
            ? analysis::noise_to_uncertainty_estimate(
                  analysis::observer_quasi_linear(e.observer, m.error_amplitude))
                  .at(w)
            : std::complex<double>(kNaN, kNaN);
    x.observer.push_back({w, m.error_amplitude, db(p), db(m.gain), degrees(p), degrees(m.gain)});
  }

  ChatterSweep& c = x.chatter;
  c.design_ts = ts;
  c.chatter_max = request.tolerances.chatter_max;
  c.ts = analysis::log_grid(ts / 10.0, ts * 10.0, std::max(request.chatter_points, 2));
  for (double t : c.ts) {
    if (cancelled()) return std::nullopt;
    const analysis::ChatterBand band =
        analysis::corrector_chatter(e.corrector, request.estimators.discretisation, t);
    c.predicted.push_back(band.predicted.value_or(kNaN));
    c.quasi_linear.push_back(band.quasi_linear);
    c.simulated.push_back(band.simulated);
  }
  if (cancelled()) return std::nullopt;
  x.verification = analysis::verify_channel(e, request.scenario.channel, scheme, ts,
                                            request.tolerances, request.scenario);
  return x;
}

// ---------------------------------------------------------------------------------------------
// Figures

const std::vector<std::string>& figure_ids() {
  static const std::vector<std::string> ids{"time-response",
                                            "estimate-errors",
                                            "uncertainty",
                                            "bode-magnitude",
                                            "bode-phase",
                                            "natural-frequency",
                                            "damping",
                                            "describing-function-corrector",
                                            "describing-function-observer",
                                            "chatter"};
  return ids;
}

bool needs_extended(std::string_view id) {
  return id == "describing-function-corrector" || id == "describing-function-observer" ||
         id == "chatter";
}

namespace {

std::vector<double> difference(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

/// On a log axis a value <= 0 cannot be drawn: it breaks the curve instead. So does a band
/// below `floor`, which is rounding, not chatter (a contracting step settles to 1e-30).
std::vector<double> positive_or_nan(std::vector<double> v, double floor = 0.0) {
  for (double& x : v) {
    if (!(x > floor)) x = kNaN;
  }
  return v;
}

/// The smallest and largest finite positive y of the figure's curves so far (1, 1 if none).
std::pair<double, double> positive_y_range(const Figure& f) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = 0.0;
  for (const Curve& c : f.curves) {
    for (double y : c.y) {
      if (std::isfinite(y) && y > 0.0) {
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
    }
  }
  return hi > 0.0 ? std::pair{lo, hi} : std::pair{1.0, 1.0};
}

}  // namespace

Figure make_figure(std::string_view id, const LiveResult& live, const ExtendedResult* extended) {
  const Trace& tr = live.trace;
  const std::string unit(position_unit(live.channel));
  const std::string rate_unit = unit + "/s";
  const std::string accel_unit = unit + "/s^2";
  const std::string ch(to_string(live.channel));
  Figure f;
  f.id = std::string(id);

  if (id == "time-response") {
    f.title = "Time response, channel " + ch;
    f.x_label = "t (s)";
    f.y_label = "position (" + unit + ")";
    f.curves.push_back({"measurement y1", tr.t, tr.y1, CurveStyle::kSteps});
    f.curves.push_back({"truth x1", tr.t, tr.x1});
    f.curves.push_back({"corrector xh1", tr.t, tr.xh1});
    if (any_finite(tr.kf1)) f.curves.push_back({"Kalman baseline", tr.t, tr.kf1});
  } else if (id == "estimate-errors") {
    f.title = "Estimate errors, channel " + ch;
    f.x_label = "t (s)";
    f.y_label = "error (" + unit + ", " + rate_unit + ")";
    f.curves.push_back({"corrector xh1 - x1", tr.t, difference(tr.xh1, tr.x1)});
    f.curves.push_back({"corrector xh2 - x2", tr.t, difference(tr.xh2, tr.x2)});
    if (any_finite(tr.kf1)) {
      f.curves.push_back({"Kalman position - x1", tr.t, difference(tr.kf1, tr.x1)});
    }
  } else if (id == "uncertainty") {
    f.title = "Uncertainty and its estimate, channel " + ch;
    f.x_label = "t (s)";
    f.y_label = "uncertainty (" + accel_unit + ")";
    // The noisy estimate first, so the truth is drawn over it.
    f.curves.push_back({"observer xh4", tr.t, tr.xh4});
    f.curves.push_back({"uncertainty sigma", tr.t, tr.sigma});
  } else if (id == "bode-magnitude" || id == "bode-phase") {
    const bool magnitude = id == "bode-magnitude";
    const analysis::ChannelAnalysis& a = live.analysis;
    f.title = std::string(magnitude ? "Bode magnitude" : "Bode phase") +
              " of the quasi-linear paths, channel " + ch +
              " (A_c1 = " + short_number(a.corrector_amplitude) + " " + unit +
              ", A_o = " + short_number(a.observer_amplitude) + " " + rate_unit + ")";
    f.x_label = "frequency (rad/s)";
    f.y_label = magnitude ? "magnitude (dB)" : "phase (deg)";
    f.log_x = true;
    const auto add = [&](const char* label, const analysis::Bode& b) {
      f.curves.push_back({label, b.frequency_rad_s, magnitude ? b.magnitude_db : b.phase_deg});
    };
    add("y1 -> xh1", a.y1_to_xh1);
    add("y2 -> xh1", a.y2_to_xh1);
    add("sigma -> xh4", a.sigma_to_xh4);
    add("n2 -> xh4", a.n2_to_xh4);
  } else if (id == "natural-frequency" || id == "damping") {
    const bool wn = id == "natural-frequency";
    const analysis::ChannelAnalysis& a = live.analysis;
    f.title = std::string(wn ? "Natural frequency" : "Damping") +
              " of the quasi-linear models against amplitude, channel " + ch;
    f.x_label = "error amplitude A_c1 (" + unit + "), A_o (" + rate_unit + ")";
    f.y_label = wn ? "natural frequency (rad/s)" : "damping ratio";
    f.log_x = true;
    f.log_y = wn;
    f.curves.push_back(
        {"corrector", a.map_amplitude, wn ? live.corrector_omega_n : live.corrector_zeta});
    f.curves.push_back(
        {"observer", a.map_amplitude, wn ? live.observer_omega_n : live.observer_zeta});
    const analysis::SecondOrder& c = a.corrector;
    const analysis::SecondOrder& o = a.observer;
    f.curves.push_back(
        {"design amplitudes",
         {a.corrector_amplitude, a.observer_amplitude},
         {wn ? c.natural_frequency() : c.damping(), wn ? o.natural_frequency() : o.damping()},
         CurveStyle::kDots});
  } else if (id == "describing-function-corrector" || id == "describing-function-observer") {
    // One figure per estimator: their gains can lie hundreds of dB apart (the paper's corrector
    // sits near -280 dB, its observer near 0 dB), which one axis cannot show.
    const bool corrector = id == "describing-function-corrector";
    f.title = std::string("Describing function of the ") + (corrector ? "corrector" : "observer") +
              ": quasi-linear model against simulation, channel " + ch;
    f.x_label = "frequency (rad/s)";
    f.y_label = "gain (dB)";
    f.log_x = true;
    if (extended) {
      const std::string path = corrector ? "y1 -> xh1" : "y2 -> xh4";
      Curve predicted{path + " quasi-linear", {}, {}};
      Curve identified{path + " simulated at Ts", {}, {}, CurveStyle::kDots};
      for (const IdentificationPoint& p : corrector ? extended->corrector : extended->observer) {
        predicted.x.push_back(p.frequency_rad_s);
        predicted.y.push_back(p.predicted_gain_db);
        identified.x.push_back(p.frequency_rad_s);
        identified.y.push_back(p.identified_gain_db);
      }
      f.curves.push_back(std::move(predicted));
      f.curves.push_back(std::move(identified));
    }
  } else if (id == "chatter") {
    f.title = "Corrector chatter band against the sample period, channel " + ch;
    f.x_label = "sample period Ts (s)";
    f.y_label = "band of xh2 - y2 (" + rate_unit + ")";
    f.log_x = true;
    f.log_y = true;
    if (extended) {
      const ChatterSweep& c = extended->chatter;
      constexpr double kNoBand = 1e-12;  // m/s or rad/s
      int drawn = 0;
      const auto add = [&](const char* label, const std::vector<double>& v, CurveStyle style) {
        Curve curve{label, c.ts, positive_or_nan(v, kNoBand), style};
        if (!any_finite(curve.y)) return;
        f.curves.push_back(std::move(curve));
        ++drawn;
      };
      add("period-2 orbit", c.predicted, CurveStyle::kLine);
      add("describing function", c.quasi_linear, CurveStyle::kLine);
      add("simulated", c.simulated, CurveStyle::kDots);
      if (drawn == 0) f.title += ": none above 1e-12 " + rate_unit + " at any Ts";
      f.curves.push_back({"tolerance chatter_max",
                          {c.ts.front(), c.ts.back()},
                          positive_or_nan({c.chatter_max, c.chatter_max})});
      // A vertical line at the set's Ts over the data, or a decade either side of a lone level.
      auto [lo, hi] = positive_y_range(f);
      if (hi <= lo * 1.0000001) {
        lo /= 10.0;
        hi *= 10.0;
      }
      f.curves.push_back({"the set's Ts", {c.design_ts, c.design_ts}, {lo, hi}});
    }
  } else {
    throw std::invalid_argument("figure: unknown id '" + std::string(id) + "'");
  }
  return f;
}

Figure overlay(Figure primary, const Figure& other, std::string_view primary_tag,
               std::string_view tag) {
  if (!primary_tag.empty()) {
    for (Curve& c : primary.curves) c.label += " (" + std::string(primary_tag) + ")";
  }
  for (Curve c : other.curves) {
    c.label += " (" + std::string(tag) + ")";
    c.compared = true;
    primary.curves.push_back(std::move(c));
  }
  return primary;
}

}  // namespace decotune::workbench
