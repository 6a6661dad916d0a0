// One tuning job: the run, the tuned preset, the JSON document and the report texts; the progress
// reporter and the signal stop around it. Shared by `decotune tune` and `decotune batch`.
#include "tune_job.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <limits>
#include <sstream>
#include <utility>
#include <variant>

#include "commands.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/tuning/seeds.hpp"
#include "json_output.hpp"
#include "svg_plot.hpp"

namespace decotune::cli {

namespace {

using tuning::Part;

// Set by SIGINT and SIGTERM while a tuning run is in progress.
std::atomic<bool> g_stop_requested{false};
// The first signal asks the search to stop; it also restores the default action, so a second
// Ctrl-C ends the program at once (signal() is async-signal-safe).
extern "C" void request_stop(int sig) {
  g_stop_requested.store(true);
  std::signal(sig, SIG_DFL);
}

struct MeanMetrics {
  double position_rms{0}, position_max{0}, velocity_rms{0}, settling_time{0}, uncertainty_rms{0},
      tracking_rms{0}, control_effort{0};
  int diverged{0};
};

MeanMetrics mean_metrics(const tuning::CostReport& r) {
  MeanMetrics m;
  const double n = r.runs.empty() ? 1.0 : static_cast<double>(r.runs.size());
  for (const auto& run : r.runs) {
    m.position_rms += run.position_rms / n;
    m.position_max += run.position_max / n;
    m.velocity_rms += run.velocity_rms / n;
    m.settling_time += run.settling_time / n;
    m.uncertainty_rms += run.uncertainty_rms / n;
    m.tracking_rms += run.tracking_rms / n;
    m.control_effort += run.control_effort / n;
    m.diverged += run.diverged ? 1 : 0;
  }
  return m;
}

/// [{"seed", "role", "values": {path: value}}] for every training and validation seed of
/// `spec`; empty when the scenario has no uncertain numbers.
nlohmann::json draws_json(const presets::Scenario& scenario, const tuning::TuningSpec& spec) {
  nlohmann::json out = nlohmann::json::array();
  std::visit(
      [&](const auto& s) {
        if (s.uncertain.empty()) return;
        const std::pair<tuning::SeedRole, int> roles[] = {
            {tuning::SeedRole::kTraining, spec.training_seeds},
            {tuning::SeedRole::kValidation, spec.validation_seeds}};
        for (const auto& [role, count] : roles) {
          for (const std::uint64_t seed : tuning::make_seeds(spec.base_seed, role, count)) {
            nlohmann::json values = nlohmann::json::object();
            for (const auto& [path, v] : draw_values(s, seed)) values[path] = json_number(v);
            out.push_back(
                {{"seed", seed},
                 {"role", role == tuning::SeedRole::kTraining ? "training" : "validation"},
                 {"values", values}});
          }
        }
      },
      scenario);
  return out;
}

/// null when not checked, else {mean_change, standard_error, kept: "tuned" | "start", reason}.
nlohmann::json held_out_json(const tuning::HeldOut& h) {
  if (!h.checked) return nullptr;
  return {{"mean_change", json_number(h.mean_change)},
          {"standard_error", json_number(h.standard_error)},
          {"kept", h.kept_start ? "start" : "tuned"},
          {"reason", h.reason}};
}

nlohmann::json metrics_json(const tuning::CostReport& r) {
  const MeanMetrics m = mean_metrics(r);
  return {{"cost", json_number(r.cost)},
          {"position_rms", json_number(m.position_rms)},
          {"position_max", json_number(m.position_max)},
          {"velocity_rms", json_number(m.velocity_rms)},
          {"settling_time", json_number(m.settling_time)},
          {"uncertainty_rms", json_number(m.uncertainty_rms)},
          {"tracking_rms", json_number(m.tracking_rms)},
          {"control_effort", json_number(m.control_effort)},
          {"diverged_runs", m.diverged}};
}

// Every metric of a run, with its weight in the objective.
struct MetricField {
  const char* key;
  const char* label;
  double tuning::RunMetrics::*value;
  double tuning::ObjectiveWeights::*weight;
  bool flight_only;
};
constexpr std::array<MetricField, 7> kMetricFields{{
    {"position_rms", "position RMS (m)", &tuning::RunMetrics::position_rms,
     &tuning::ObjectiveWeights::position_rms, false},
    {"position_max", "position max (m)", &tuning::RunMetrics::position_max,
     &tuning::ObjectiveWeights::position_max, false},
    {"velocity_rms", "velocity RMS (m/s)", &tuning::RunMetrics::velocity_rms,
     &tuning::ObjectiveWeights::velocity_rms, false},
    {"settling_time", "settling time (s)", &tuning::RunMetrics::settling_time,
     &tuning::ObjectiveWeights::settling_time, false},
    {"uncertainty_rms", "uncertainty RMS", &tuning::RunMetrics::uncertainty_rms,
     &tuning::ObjectiveWeights::uncertainty_rms, false},
    {"tracking_rms", "tracking RMS (m)", &tuning::RunMetrics::tracking_rms,
     &tuning::ObjectiveWeights::tracking_rms, true},
    {"control_effort", "control effort (N m)", &tuning::RunMetrics::control_effort,
     &tuning::ObjectiveWeights::control_effort, true},
}};

std::vector<double> metric_values(const tuning::CostReport& r, double tuning::RunMetrics::*m) {
  std::vector<double> v;
  v.reserve(r.runs.size());
  for (const auto& run : r.runs) v.push_back(run.*m);
  return v;
}

nlohmann::json spread_json(const tuning::Spread& s) {
  return {{"mean", json_number(s.mean)},
          {"std", json_number(s.std)},
          {"worst", json_number(s.worst)},
          {"p90", json_number(s.p90)}};
}

/// {"cost": {mean, std, worst, p90}, "position_rms": {...}, ...} over the seeds of a report.
nlohmann::json spreads_json(const tuning::CostReport& r) {
  nlohmann::json out = {{"cost", spread_json(tuning::spread(r.seed_costs))}};
  for (const MetricField& f : kMetricFields) {
    out[f.key] = spread_json(tuning::spread(metric_values(r, f.value)));
  }
  return out;
}

/// The mean metrics of a report without its cost: the "metrics" of a sensitivity row.
nlohmann::json run_metrics_json(const tuning::CostReport& r) {
  nlohmann::json m = metrics_json(r);
  m.erase("cost");
  return m;
}

/// "the tuned set is worse than the start on paper-flight: tracking_rms 0.0741 -> 0.103 (+39 %)".
std::string worsening_sentence(const tuning::Worsening& w) {
  std::string change;
  if (w.before != 0.0 && std::isfinite(w.before) && std::isfinite(w.after)) {
    change = " (+" + text(std::round((w.after / w.before - 1.0) * 1000.0) / 10.0) + " %)";
  }
  return "the tuned set is worse than the start on " + w.scenario + ": " + w.metric + " " +
         text(w.before) + " -> " + text(w.after) + change;
}

std::string percent_change(double factor) {
  const long pct = std::lround((factor - 1.0) * 100.0);
  return (pct > 0 ? "+" : "") + std::to_string(pct) + " %";
}

std::string bound_sentence(const tuning::FreeParameter& p, const tuning::BoundFlag& f) {
  std::ostringstream s;
  s.precision(6);
  s << parameter_name(p) << " = " << f.value << " is "
    << (std::fabs(f.value - f.limit) <= 1e-9 * std::fabs(f.limit) ? "on its "
                                                                  : "within 1 % of its ")
    << (f.upper ? "upper" : "lower") << " bound " << f.limit << " ("
    << (p.log_scale ? "log" : "linear") << " scale): " << f.advice;
  return s.str();
}

/// The ids of the constraints a report violates (g above the optimiser's feasibility slack).
std::vector<std::string> violated(const tuning::CostReport& r,
                                  const std::vector<std::string>& ids) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < r.constraints.size() && i < ids.size(); ++i) {
    if (!(r.constraints[i] <= tuning::kFeasibilitySlack)) out.push_back(ids[i]);
  }
  return out;
}

std::string markdown_text(const TuneJob& job, const TuneJobResult& out) {
  const presets::Preset& preset = job.preset;
  const std::string& scenario_name = out.scenario_name;
  const tuning::TuningSpec& spec = job.spec;
  const tuning::TuneResult& r = out.result;
  const std::vector<std::string>& before = out.violated_before;
  const std::vector<std::string>& after = out.violated_after;
  const bool flight = std::holds_alternative<QuadrotorScenario>(job.scenario);
  std::ostringstream md;
  md.precision(6);
  md << "# Tuning report: preset '" << preset.name << "' on scenario '" << scenario_name << "'\n\n";
  md << "Termination: **" << to_string(r.termination) << "** after " << r.evaluations
     << " evaluations (" << format_seconds(r.elapsed_s) << "). "
     << (r.decoupled ? "Corrector and observer were tuned as two independent sub-problems (the "
                       "scenario is open loop, so neither's parameters move the other's "
                       "metrics)."
                     : "All free parameters were tuned as one problem.")
     << "\n\n";
  md << "## Free parameters\n\n| parameter | lower | upper | scale | start | tuned | on a bound |\n"
        "|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const auto& p = spec.parameters[i];
    std::string flag;
    for (const tuning::BoundFlag& f : out.bounds) {
      if (f.parameter == i) flag = f.upper ? "**upper**" : "**lower**";
    }
    md << "| " << parameter_name(p) << " | " << p.lower << " | " << p.upper << " | "
       << (p.log_scale ? "log" : "linear") << " | "
       << tuning::get(r.initial.estimators, r.initial.control, p) << " | "
       << tuning::get(r.tuned.estimators, r.tuned.control, p) << " | " << flag << " |\n";
  }
  md << "\n";
  if (out.bounds.empty()) {
    md << "No tuned parameter is within 1 % of a bound (of the range's width, in log(value) for "
          "a log-scale parameter).\n";
  } else {
    md << "**" << out.bounds.size() << " of " << spec.parameters.size()
       << " tuned parameters are within 1 % of a bound** (of the range's width, in log(value) "
          "for a log-scale parameter): the optimum may lie beyond it, and the result is the "
          "bound's rather than the problem's.\n\n";
    for (const tuning::BoundFlag& f : out.bounds) {
      md << "- " << bound_sentence(spec.parameters[f.parameter], f) << ".\n";
    }
  }
  const auto& w = flight ? spec.objective.flight_weights : spec.objective.weights;
  md << "\n## Objective\n\nPer run: " << w.position_rms << " position_rms + " << w.position_max
     << " position_max + " << w.velocity_rms << " velocity_rms + " << w.settling_time
     << " settling_time + " << w.chatter << " chatter + " << w.uncertainty_rms
     << " uncertainty_rms + " << w.tracking_rms << " tracking_rms + " << w.control_effort
     << " control_effort; over " << spec.training_seeds << " training seeds by "
     << to_string(spec.objective.aggregation) << ". Held-out validation: " << spec.validation_seeds
     << " seeds.\n\n";
  md << "## Sub-problems\n\n| part | algorithm | termination | evaluations | cost before | "
        "cost after | message |\n|---|---|---|---|---|---|---|\n";
  for (const auto& s : r.sub_problems) {
    md << "| " << to_string(s.part) << " | " << to_string(s.summary.algorithm)
       << (s.summary.wrapped_in_auglag ? " in auglag" : "") << " | "
       << to_string(s.summary.termination) << " | " << s.summary.evaluations << " | "
       << s.summary.initial_cost << " | " << s.summary.final_cost << " | " << s.summary.message
       << " |\n";
  }
  md << "\nHeld out: each search's result is checked on the validation seeds and kept only when "
        "it is better than the start by more than "
     << tuning::kHeldOutMargin << " standard errors of the per-run change.\n\n";
  for (const auto& s : r.sub_problems) {
    md << "- " << to_string(s.part) << ": "
       << (s.held_out.checked ? s.held_out.reason
                              : std::string("not checked (fewer than two validation seeds, an "
                                            "aggregation other than the mean, or no change)"))
       << ".\n";
  }
  md << "\n## Before and after (mean over the seeds)\n\n"
        "| | training before | training after | validation before | validation after |\n"
        "|---|---|---|---|---|\n";
  const MeanMetrics m[4] = {mean_metrics(r.initial_training), mean_metrics(r.final_training),
                            mean_metrics(r.initial_validation), mean_metrics(r.final_validation)};
  const double costs[4] = {r.initial_training.cost, r.final_training.cost,
                           r.initial_validation.cost, r.final_validation.cost};
  auto row = [&](const char* name, auto get_value) {
    md << "| " << name;
    for (int i = 0; i < 4; ++i) md << " | " << get_value(i);
    md << " |\n";
  };
  row("cost", [&](int i) { return costs[i]; });
  row("position RMS (m)", [&](int i) { return m[i].position_rms; });
  row("position max (m)", [&](int i) { return m[i].position_max; });
  row("velocity RMS (m/s)", [&](int i) { return m[i].velocity_rms; });
  row("uncertainty RMS", [&](int i) { return m[i].uncertainty_rms; });
  row("settling time (s)", [&](int i) { return m[i].settling_time; });
  row("tracking RMS (m)", [&](int i) { return m[i].tracking_rms; });
  row("diverged runs", [&](int i) { return m[i].diverged; });
  md << "\nA validation cost far above the training cost means the tuning fitted the training "
        "seeds' noise.\n\n";

  md << "## On other scenarios\n\nThe start and the tuned set on the validation seeds of every "
        "scenario of the run (training: the cost was taken over it), mean over the seeds.\n\n";
  if (r.scenarios.empty()) {
    md << "Not evaluated (no validation seeds).\n\n";
  } else {
    md << "| scenario | role | cost before | cost after | position RMS before | after | "
          "tracking RMS before | after | diverged before | after |\n"
          "|---|---|---|---|---|---|---|---|---|---|\n";
    for (const tuning::ScenarioOutcome& o : r.scenarios) {
      md << "| " << o.name << " | " << (o.training ? "training" : "validation");
      if (!o.skipped.empty()) {
        md << " | skipped: " << o.skipped << " | | | | | | | |\n";
        continue;
      }
      const MeanMetrics b = mean_metrics(o.before), a = mean_metrics(o.after);
      md << " | " << o.before.cost << " | " << o.after.cost << " | " << b.position_rms << " | "
         << a.position_rms << " | ";
      if (o.flight) {
        md << b.tracking_rms << " | " << a.tracking_rms;
      } else {
        md << "- | -";
      }
      md << " | " << b.diverged << " | " << a.diverged << " |\n";
    }
    md << "\n";
    if (r.worse.empty()) {
      md << "The tuned set is nowhere worse than the start (no mean grew by more than "
         << tuning::kWorseTolerance * 100.0 << " %).\n\n";
    } else {
      md << "**Warning: the tuned set is worse than the start in " << r.worse.size()
         << (r.worse.size() == 1 ? " place" : " places") << "** (a mean that grew by more than "
         << tuning::kWorseTolerance * 100.0 << " %):\n\n";
      for (const tuning::Worsening& worse : r.worse) {
        md << "- " << worsening_sentence(worse) << "\n";
      }
      md << "\n";
    }
  }

  md << "## Spread over the seeds\n\nMean, standard deviation, worst (largest) and 90th "
        "percentile of each run's cost and metrics over the seeds, before and after.\n\n";
  const std::pair<const char*, const tuning::CostReport*> sets[2][2] = {
      {{"training", &r.initial_training}, {"training", &r.final_training}},
      {{"validation", &r.initial_validation}, {"validation", &r.final_validation}}};
  for (const auto& set : sets) {
    md << "### " << (set[0].first[0] == 't' ? "Training" : "Validation") << " seeds ("
       << set[0].second->runs.size() << ")\n\n"
       << "| | before mean | std | worst | p90 | after mean | std | worst | p90 |\n"
          "|---|---|---|---|---|---|---|---|---|\n";
    auto spread_row = [&](const char* name, const tuning::Spread& b, const tuning::Spread& a) {
      md << "| " << name << " | " << b.mean << " | " << b.std << " | " << b.worst << " | " << b.p90
         << " | " << a.mean << " | " << a.std << " | " << a.worst << " | " << a.p90 << " |\n";
    };
    spread_row("cost", tuning::spread(set[0].second->seed_costs),
               tuning::spread(set[1].second->seed_costs));
    for (const MetricField& f : kMetricFields) {
      if (f.flight_only && !flight) continue;
      spread_row(f.label, tuning::spread(metric_values(*set[0].second, f.value)),
                 tuning::spread(metric_values(*set[1].second, f.value)));
    }
    md << "\n";
  }

  md << "## Local sensitivity\n\n";
  if (r.sensitivity.empty()) {
    md << "Not evaluated ("
       << (r.termination == tuning::Termination::kStopped ? "the run was stopped"
           : spec.validation_seeds == 0                   ? "there are no validation seeds"
                                                          : "not asked for")
       << ").\n\n";
  } else {
    std::vector<const MetricField*> weighted;
    for (const MetricField& f : kMetricFields) {
      if (w.*f.weight != 0.0) weighted.push_back(&f);
    }
    md << "The cost and the objective's metrics (mean over the " << spec.validation_seeds
       << " validation seeds) with one tuned parameter at a time changed by -50 %, -10 %, +10 % "
          "and +50 % (clipped to its bounds), the others at their tuned values. The tuned set's "
          "validation cost is "
       << r.final_validation.cost << ". " << r.sensitivity.size() << " evaluations ("
       << r.sensitivity.size() * static_cast<std::size_t>(spec.validation_seeds) << " runs) in "
       << format_seconds(r.sensitivity_elapsed_s) << ", not counted in the time above.\n\n";
    md << "| parameter | change | value | cost | cost change";
    for (const MetricField* f : weighted) md << " | " << f->label;
    md << " |\n|---|---|---|---|---";
    for (std::size_t i = 0; i < weighted.size(); ++i) md << "|---";
    md << "|\n";
    for (const tuning::SensitivityRow& point : r.sensitivity) {
      const double base = r.final_validation.cost;
      const double change = base != 0.0 ? (point.report.cost - base) / base * 100.0 : 0.0;
      char pct[32];
      decotune::c_snprintf(pct, sizeof pct, "%+.2f %%", change);
      md << "| " << parameter_name(spec.parameters[point.parameter]) << " | "
         << percent_change(point.factor) << " | " << point.value
         << (point.clipped ? " (clipped)" : "") << " | " << point.report.cost << " | " << pct;
      const nlohmann::json mj = run_metrics_json(point.report);
      for (const MetricField* f : weighted) {
        const nlohmann::json& v = mj[f->key];
        md << " | ";
        if (v.is_number()) {
          md << v.get<double>();
        } else {
          md << "n/a";
        }
      }
      md << " |\n";
    }
    md << "\n![tornado plot of the cost](sensitivity.svg)\n\nEach bar spans the tuned "
          "validation cost and the costs at the two changes of one parameter: thick -10 % and "
          "+10 %, thin -50 % and +50 %; the widest at the top. A wide bar is a parameter the "
          "result is sensitive to; a flat one could be left at any value nearby. A clipped "
          "change (a parameter on its bound) evaluates the bound itself.\n\n";
  }
  md << "## Constraints\n\n";
  auto list = [&md](const char* when, const std::vector<std::string>& ids) {
    md << when << ": ";
    if (ids.empty()) {
      md << "all satisfied.\n\n";
      return;
    }
    md << ids.size() << " violated: ";
    for (std::size_t i = 0; i < ids.size(); ++i) md << (i ? ", " : "") << "`" << ids[i] << "`";
    md << ".\n\n";
  };
  list("Before", before);
  list("After", after);
  md << "## Cost history\n\n![best cost against evaluations](cost_history.svg)\n";
  return md.str();
}

PlotSpec history_plot(const tuning::TuneResult& r) {
  PlotSpec spec{"Best cost against evaluations", "evaluation", "best cost", {}, true};
  for (const auto& s : r.sub_problems) {
    PlotSeries series{std::string(to_string(s.part)), {}, s.summary.history};
    for (std::size_t i = 0; i < s.summary.history.size(); ++i) {
      series.x.push_back(static_cast<double>(i + 1));
    }
    spec.series.push_back(std::move(series));
  }
  return spec;
}

}  // namespace

bool stop_requested() noexcept { return g_stop_requested.load(); }

std::string parameter_name(const tuning::FreeParameter& p) {
  const std::string q(to_string(p.quantity));
  if (tuning::is_control(p.quantity) || !p.channel) return q;
  return std::string(to_string(*p.channel)) + "." + q;
}

StopOnSignals::StopOnSignals() {
  g_stop_requested.store(false);
  previous_int_ = std::signal(SIGINT, request_stop);
  previous_term_ = std::signal(SIGTERM, request_stop);
}

StopOnSignals::~StopOnSignals() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
}

std::string format_seconds(double s) {
  char buffer[32];
  if (s < 60.0) {
    decotune::c_snprintf(buffer, sizeof buffer, "%.1f s", s);
  } else {
    decotune::c_snprintf(buffer, sizeof buffer, "%d min %02d s", static_cast<int>(s / 60.0),
                         static_cast<int>(std::fmod(s, 60.0)));
  }
  return buffer;
}

bool is_terminal(const std::ostream& err) {
  return &err == &std::cerr && ::isatty(STDERR_FILENO) == 1;
}

ProgressReporter::ProgressReporter(std::ostream& err, bool terminal, int budget, std::string label)
    : err_(err), terminal_(terminal), budget_(budget), label_(std::move(label)) {}

bool ProgressReporter::operator()(Part part, const tuning::Progress& p) {
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (part != part_ && seen_) print(last_progress_);  // how the previous part ended
  if (part != part_ || since >= (terminal_ ? 0.1 : 5.0) || p.evaluations == 1) {
    if (part != part_ && terminal_ && drawn_) err_ << '\n';
    part_ = part;
    last_ = now;
    print(p);
    printed_ = p.evaluations;
  }
  part_ = part;
  last_progress_ = p;
  seen_ = true;
  return !g_stop_requested.load();
}

void ProgressReporter::finish() {
  if (seen_ && printed_ != last_progress_.evaluations) print(last_progress_);
  if (terminal_ && drawn_) err_ << '\n';
  err_.flush();
}

void ProgressReporter::print(const tuning::Progress& p) {
  const double rate = p.evaluations > 0 ? p.elapsed_s / p.evaluations : 0.0;
  const double eta = rate * std::max(0, budget_ - p.evaluations);
  char line[300];
  if (terminal_) {
    const int width = 24;
    const int filled = budget_ > 0 ? std::min(width, p.evaluations * width / budget_) : width;
    decotune::c_snprintf(line, sizeof line, "\r%-9s [%s%s] %d/%d evals  best %.6g  %s  ETA %s   ",
                         std::string(to_string(part_)).c_str(), std::string(filled, '#').c_str(),
                         std::string(width - filled, '.').c_str(), p.evaluations, budget_,
                         p.best_cost, format_seconds(p.elapsed_s).c_str(),
                         format_seconds(eta).c_str());
    drawn_ = true;
  } else {
    decotune::c_snprintf(
        line, sizeof line, "%s: %s: %d/%d evaluations, best cost %.6g, %s elapsed, ETA %s\n",
        label_.c_str(), std::string(to_string(part_)).c_str(), p.evaluations, budget_, p.best_cost,
        format_seconds(p.elapsed_s).c_str(), format_seconds(eta).c_str());
  }
  err_ << line;
  err_.flush();
}

nlohmann::json parameters_json(const tuning::TuningSpec& spec, const tuning::Candidate& c) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : spec.parameters) {
    params[parameter_name(p)] = tuning::get(c.estimators, c.control, p);
  }
  return params;
}

TuneJobResult run_tune_job(const TuneJob& job, const tuning::TuneOptions& options) {
  const presets::Preset& preset = job.preset;
  const tuning::TuningSpec& spec = job.spec;
  TuneJobResult out;
  out.scenario_name = presets::scenario_name(job.scenario);
  const tuning::Candidate start{preset.estimators, preset.control};
  // The scenario lists, loaded here: the tuning library reads no files.
  tuning::TuneOptions with_lists = options;
  const auto load = [](const std::vector<tuning::ScenarioRef>& refs) {
    std::vector<tuning::NamedScenario> loaded;
    for (const tuning::ScenarioRef& ref : refs) {
      presets::ListedScenario l = presets::load_listed_scenario(ref);
      loaded.push_back({std::move(l.name), std::move(l.scenario)});
    }
    return loaded;
  };
  with_lists.training_scenarios = load(presets::training_scenarios(spec, job.scenario));
  with_lists.validation_scenarios = load(presets::validation_scenarios(spec, job.scenario));
  out.result = tuning::tune(job.scenario, start, preset.tolerances, spec, with_lists);
  if (!out.result.scenarios.empty()) out.result.scenarios.front().name = out.scenario_name;
  for (tuning::Worsening& w : out.result.worse) {
    if (w.scenario.empty()) w.scenario = out.scenario_name;
  }
  const tuning::TuneResult& result = out.result;

  out.violated_before = violated(result.initial_training, result.constraint_ids);
  out.violated_after = violated(result.final_training, result.constraint_ids);
  out.stopped = result.termination == tuning::Termination::kStopped;
  out.bounds = tuning::bound_flags(spec.parameters, result.tuned);
  const std::vector<std::string>& before = out.violated_before;
  const std::vector<std::string>& after = out.violated_after;

  presets::Preset& tuned = out.tuned;
  tuned = preset;
  tuned.name = preset.name + "-tuned";
  tuned.description = "Tuned by decotune tune from '" + preset.name + "' on '" + out.scenario_name +
                      "' (" + std::to_string(result.evaluations) + " evaluations, cost " +
                      text(result.initial_cost) + " -> " + text(result.final_cost) + ")";
  tuned.estimators = result.tuned.estimators;
  tuned.control = result.tuned.control;
  tuned.scenario = job.scenario;

  nlohmann::json doc = {
      {"preset", preset.name},
      {"scenario", out.scenario_name},
      {"initial_cost", json_number(result.initial_cost)},
      {"final_cost", json_number(result.final_cost)},
      {"validation",
       {{"initial_cost", json_number(result.initial_validation_cost)},
        {"final_cost", json_number(result.final_validation_cost)},
        {"seeds", spec.validation_seeds}}},
      {"evaluations", result.evaluations},
      {"termination", to_string(result.termination)},
      {"decoupled", result.decoupled},
      {"params", parameters_json(spec, result.tuned)},
      {"initial_params", parameters_json(spec, result.initial)},
      {"training_seeds", spec.training_seeds},
      {"elapsed_s", result.elapsed_s},
      {"constraints",
       {{"satisfied", after.empty()}, {"violated", after}, {"violated_before", before}}},
      {"metrics",
       {{"training_before", metrics_json(result.initial_training)},
        {"training_after", metrics_json(result.final_training)},
        {"validation_before", metrics_json(result.initial_validation)},
        {"validation_after", metrics_json(result.final_validation)}}},
  };
  // The scenario's uncertain numbers as each training and validation run drew them.
  const nlohmann::json draws = draws_json(job.scenario, spec);
  if (!draws.empty()) doc["draws"] = draws;
  nlohmann::json subs = nlohmann::json::array();
  for (const auto& s : result.sub_problems) {
    subs.push_back({{"part", to_string(s.part)},
                    {"algorithm", to_string(s.summary.algorithm)},
                    {"wrapped_in_auglag", s.summary.wrapped_in_auglag},
                    {"termination", to_string(s.summary.termination)},
                    {"message", s.summary.message},
                    {"evaluations", s.summary.evaluations},
                    {"initial_cost", json_number(s.summary.initial_cost)},
                    {"final_cost", json_number(s.summary.final_cost)},
                    {"feasible", s.summary.feasible},
                    {"held_out", held_out_json(s.held_out)}});
  }
  doc["sub_problems"] = subs;
  nlohmann::json bounds = nlohmann::json::array();
  for (const tuning::BoundFlag& f : out.bounds) {
    const tuning::FreeParameter& p = spec.parameters[f.parameter];
    bounds.push_back({{"param", parameter_name(p)},
                      {"value", json_number(f.value)},
                      {"bound", f.upper ? "upper" : "lower"},
                      {"limit", json_number(f.limit)},
                      {"scale", p.log_scale ? "log" : "linear"},
                      {"hard", f.hard},
                      {"advice", f.advice}});
  }
  doc["bounds"] = bounds;
  doc["spread"] = {
      {"training",
       {{"before", spreads_json(result.initial_training)},
        {"after", spreads_json(result.final_training)}}},
      {"validation",
       {{"before", spreads_json(result.initial_validation)},
        {"after", spreads_json(result.final_validation)}}},
  };
  nlohmann::json sensitivity = nlohmann::json::array();
  for (const tuning::SensitivityRow& row : result.sensitivity) {
    sensitivity.push_back({{"param", parameter_name(spec.parameters[row.parameter])},
                           {"factor", row.factor},
                           {"value", json_number(row.value)},
                           {"clipped", row.clipped},
                           {"cost", json_number(row.report.cost)},
                           {"metrics", run_metrics_json(row.report)}});
  }
  doc["sensitivity"] = sensitivity;
  nlohmann::json scenarios = nlohmann::json::array();
  for (const tuning::ScenarioOutcome& o : result.scenarios) {
    nlohmann::json s = {
        {"name", o.name}, {"role", o.training ? "training" : "validation"}, {"flight", o.flight}};
    if (o.skipped.empty()) {
      s["before"] = metrics_json(o.before);
      s["after"] = metrics_json(o.after);
    } else {
      s["skipped"] = o.skipped;
    }
    scenarios.push_back(std::move(s));
  }
  doc["scenarios"] = scenarios;
  nlohmann::json worse = nlohmann::json::array();
  for (const tuning::Worsening& w : result.worse) {
    worse.push_back({{"scenario", w.scenario},
                     {"metric", w.metric},
                     {"before", json_number(w.before)},
                     {"after", json_number(w.after)}});
  }
  doc["worse"] = worse;
  out.document = std::move(doc);
  return out;
}

std::string params_json_text(const TuneJob& job, const TuneJobResult& r) {
  return nlohmann::json{{"preset", r.tuned.name},
                        {"params", parameters_json(job.spec, r.result.tuned)}}
             .dump(2) +
         "\n";
}

std::string markdown_report(const TuneJob& job, const TuneJobResult& r) {
  return markdown_text(job, r);
}

std::string cost_history_svg(const TuneJobResult& r) { return render_svg(history_plot(r.result)); }

std::string sensitivity_svg(const TuneJob& job, const TuneJobResult& r) {
  const tuning::TuneResult& result = r.result;
  TornadoSpec spec{"Cost on the validation seeds, one parameter changed at a time",
                   "cost",
                   "-10 % .. +10 %",
                   "-50 % .. +50 %",
                   result.final_validation.cost,
                   {}};
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  struct Row {
    TornadoBar bar;
    double inner, outer;  // widths, for the order
    std::size_t index;
  };
  std::vector<Row> rows;
  for (std::size_t i = 0; i < job.spec.parameters.size(); ++i) {
    TornadoBar bar{parameter_name(job.spec.parameters[i]), kNaN, kNaN, kNaN, kNaN};
    bool any = false;
    for (const tuning::SensitivityRow& s : result.sensitivity) {
      if (s.parameter != i) continue;
      any = true;
      const double c = s.report.cost;
      if (s.factor == 0.9) bar.inner_low = c;
      if (s.factor == 1.1) bar.inner_high = c;
      if (s.factor == 0.5) bar.outer_low = c;
      if (s.factor == 1.5) bar.outer_high = c;
    }
    if (!any) continue;
    auto width = [&](double a, double b) {
      double lo = spec.centre, hi = spec.centre;
      for (double v : {a, b}) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      return hi - lo;
    };
    rows.push_back(
        {bar, width(bar.inner_low, bar.inner_high), width(bar.outer_low, bar.outer_high), i});
  }
  // Widest first (the inner change, then the outer), parameter order on ties.
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    if (a.inner != b.inner) return a.inner > b.inner;
    return a.outer > b.outer;
  });
  for (Row& row : rows) spec.bars.push_back(std::move(row.bar));
  return render_tornado_svg(spec);
}

std::string worse_lines(const TuneJobResult& r, std::string_view label) {
  std::string lines;
  for (const tuning::Worsening& w : r.result.worse) {
    lines += std::string(label) + ": " + worsening_sentence(w) + "\n";
  }
  return lines;
}

std::string bound_flag_lines(const TuneJob& job, const TuneJobResult& r) {
  std::string lines;
  for (const tuning::BoundFlag& f : r.bounds) {
    lines += "decotune tune: " + bound_sentence(job.spec.parameters[f.parameter], f) + "\n";
  }
  return lines;
}

}  // namespace decotune::cli
