// decotune simulate: a preset's estimators on a scenario (the open-loop double integrator of one
// channel, or the closed-loop quadrotor flight of all six), metrics and an optional trace.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "csv_trace.hpp"
#include "decotune/engine/flight.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/presets/atomic_file.hpp"
#include "decotune/presets/presets.hpp"
#include "json_output.hpp"
#include "out_folder.hpp"
#include "svg_plot.hpp"

namespace decotune::cli {

namespace fs = std::filesystem;

std::string text(double v) {
  char buffer[32];
  decotune::c_snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

void require_positive(const std::optional<double>& v, const char* flag, const char* what) {
  if (v && !(std::isfinite(*v) && *v > 0.0)) {
    throw UsageError(std::string(flag) + ": expected " + what + ", got " + text(*v));
  }
}

std::uint64_t parse_seed(const std::string& text, const char* flag) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw UsageError(std::string(flag) +
                     ": expected an integer in [0, 18446744073709551615], got '" + text + "'");
  }
  return value;
}

Channel parse_channel_flag(const std::string& name, const char* flag) {
  const auto c = parse_channel(name);
  if (!c) {
    throw UsageError(std::string(flag) + ": expected x, y, z, psi, theta or phi, got '" + name +
                     "'");
  }
  return *c;
}

Channel scenario_channel_flag(const std::string& name, const char* flag,
                              const DoubleIntegratorScenario& scenario, bool flight_too) {
  const Channel c = parse_channel_flag(name, flag);
  if (is_angular(c) == is_angular(scenario.channel)) return c;
  const bool angle = is_angular(scenario.channel);
  throw UsageError(
      std::string(flag) + ": expected " + (angle ? "psi, theta or phi" : "x, y or z") +
      " with the scenario '" + scenario.name + "' (its channel is " +
      std::string(to_string(scenario.channel)) + ": its error bound, noise and trajectory are in " +
      std::string(position_unit(scenario.channel)) + "), got '" + name + "', " +
      (angle ? "a position channel in m" : "an attitude channel in rad") + "; for " + name +
      " give --scenario a file whose channel: is " + (angle ? "x, y or z" : "psi, theta or phi") +
      (flight_too ? ", or fly the quadrotor scenario paper-flight" : ""));
}

namespace {
std::string format(const char* fmt, double a, double b) {
  char buffer[128];
  decotune::c_snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

/// {"step", "t_s", "state": {name: value}} of a diverged run (a non-finite value is null).
/// The uncertain numbers as run `seed` drew them: {"seed", "values": {path: value}}.
template <class S>
nlohmann::json draws_json(const S& scenario, std::uint64_t seed) {
  nlohmann::json values = nlohmann::json::object();
  for (const auto& [path, v] : draw_values(scenario, seed)) values[path] = json_number(v);
  return {{"seed", seed}, {"values", values}};
}

nlohmann::json divergence_json(const Divergence& d) {
  nlohmann::json state = nlohmann::json::object();
  for (const auto& [name, value] : d.state) state[name] = json_number(value);
  return {{"step", d.step}, {"t_s", d.t_s}, {"state", state}};
}

/// What every run shares: the loaded preset (with the flags' overrides applied) and the flags.
struct Run {
  const SimulateArgs& args;
  presets::Preset& preset;
  std::uint64_t seed;
  double duration_s;       ///< the flag's or the scenario's (s)
  std::string_view plant;  ///< "double-integrator" or "quadrotor", as the file names it
};

int simulate_double_integrator(const Run& run, DoubleIntegratorScenario scenario, std::ostream& out,
                               std::ostream& err) {
  const SimulateArgs& args = run.args;
  const EstimatorSet& estimators = run.preset.estimators;
  if (!args.channel.empty()) {
    scenario.channel = scenario_channel_flag(args.channel, "--channel", scenario, true);
  }
  const double duration = run.duration_s;

  SimulationOptions options;
  options.seed = run.seed;
  options.duration_s = args.duration_s;
  options.trace_decimation = args.decimation;

  std::optional<OutFolder> folder;
  std::unique_ptr<presets::AtomicFile> trace_file;
  if (!args.out_dir.empty()) {
    folder.emplace(args.out_dir);
    trace_file = std::make_unique<presets::AtomicFile>(folder->path() / "trace.csv");
    write_trace_header(trace_file->stream(), scenario.channel);
    options.trace = [&stream = trace_file->stream()](const TraceSample& s) {
      write_trace_row(stream, s);
    };
  }

  const SimulationResult result = simulate(scenario, estimators, options);
  const bool diverged = result.status == SimulationStatus::kDiverged;

  nlohmann::json doc = {
      {"preset", run.preset.name},
      {"scenario", scenario.name},
      {"plant", run.plant},
      {"channel", to_string(scenario.channel)},
      {"seed", options.seed},
      {"duration_s", duration},
      {"sample_period_s", estimators.sample_period_s},
      {"discretisation", to_string(estimators.discretisation)},
      {"status", diverged ? "diverged" : "completed"},
      {"end_time_s", result.end_time_s},
      {"estimator_steps", result.estimator_steps},
      {"metrics", to_json(result.metrics)},
  };
  if (diverged) doc["message"] = result.message;
  if (result.divergence) doc["diverged_at"] = divergence_json(*result.divergence);
  if (!scenario.uncertain.empty()) doc["draws"] = draws_json(scenario, options.seed);

  if (trace_file) {
    presets::AtomicFile metrics(folder->path() / "metrics.json");
    metrics.stream() << doc.dump(2) << '\n';
    presets::AtomicFile* const run_files[] = {trace_file.get(), &metrics};
    presets::commit_all(run_files);
    folder->keep();
  }

  if (args.json) {
    out << doc.dump(2) << '\n';
  } else {
    const Metrics& m = result.metrics;
    const std::string p(position_unit(scenario.channel));
    out << "decotune simulate: preset '" << run.preset.name << "', scenario '" << scenario.name
        << "', channel " << to_string(scenario.channel) << ", seed " << options.seed << "\n"
        << format("  %g s of plant at %g s steps", duration, scenario.plant_step_s)
        << format(", estimators at Ts = %g s (%g Hz), ", estimators.sample_period_s,
                  1.0 / estimators.sample_period_s)
        << to_string(estimators.discretisation) << "\n"
        << format("  metrics over t >= %g s (%g samples)\n", scenario.settle_after_s,
                  static_cast<double>(m.position_error.count()));
    auto row = [&](const char* name, const ErrorStats& s, const std::string& unit) {
      char buffer[160];
      decotune::c_snprintf(buffer, sizeof buffer, "  %-34s %12.6g %12.6g  %s\n", name, s.rms(),
                           s.max_abs(), unit.c_str());
      out << buffer;
    };
    char header[160];
    decotune::c_snprintf(header, sizeof header, "  %-34s %12s %12s\n", "", "RMS", "max");
    out << header;
    row("position error  xh1 - x1", m.position_error, p);
    row("velocity error  xh2 - x2", m.velocity_error, p + "/s");
    row("observer velocity error xh3 - x2", m.observer_velocity_error, p + "/s");
    row("uncertainty error  xh4 - sigma", m.uncertainty_error, p + "/s^2");
    row("position measurement error y1 - x1", m.measurement_error, p);
    row("velocity measurement error y2 - x2", m.velocity_measurement_error, p + "/s");
    if (m.baseline_position_error.count() > 0) {
      row("Kalman baseline position error", m.baseline_position_error, p);
      row("Kalman baseline velocity error", m.baseline_velocity_error, p + "/s");
    }
    auto settle = [&](const char* name, const std::optional<double>& t, double tol,
                      const std::string& unit) {
      char buffer[160];
      if (t) {
        decotune::c_snprintf(buffer, sizeof buffer, "  %-34s %12.6g s (band %g %s)\n", name, *t,
                             tol, unit.c_str());
      } else {
        decotune::c_snprintf(buffer, sizeof buffer, "  %-34s %12s   (band %g %s)\n", name,
                             "not settled", tol, unit.c_str());
      }
      out << buffer;
    };
    settle("position settling time", m.position_settling_time_s, scenario.position_tolerance_m, p);
    settle("uncertainty settling time", m.uncertainty_settling_time_s,
           scenario.uncertainty_tolerance, p + "/s^2");
    if (folder) out << "  trace: " << (folder->path() / "trace.csv").string() << "\n";
  }
  if (diverged) {
    err << "decotune: simulation " << result.message << '\n';
    return kExitNegative;
  }
  return kExitOk;
}

/// At most this many points of each curve of a flight's plots are held in memory, however long
/// the flight: the plots of a long run cost what a short run's do, not gigabytes.
constexpr std::size_t kMaxPlotPoints = 20000;

/// One curve of a flight plot, in bounded memory. Up to kMaxPlotPoints samples are kept as they
/// come; beyond that the run's time span is cut into kMaxPlotPoints / 2 equal bins, each keeping
/// its lowest and its highest sample in time order. That is what render_svg keeps of a pixel
/// column anyway (there are far fewer columns than bins), so spikes such as a GPS jump stay in
/// the figure. A non-finite sample still breaks the curve in its bin.
class PlotCurve {
 public:
  explicit PlotCurve(double duration_s) : duration_s_(duration_s) {}

  void add(double t, double y) {
    if (bins_.empty()) {
      x_.push_back(t);
      y_.push_back(y);
      if (x_.size() > kMaxPlotPoints) pool();
      return;
    }
    Bin& b = bins_[bin_of(t)];
    if (!std::isfinite(y)) {
      b.gap = true;
    } else {
      if (b.count == 0 || y < b.low_y) {
        b.low_t = t;
        b.low_y = y;
      }
      if (b.count == 0 || y > b.high_y) {
        b.high_t = t;
        b.high_y = y;
      }
      ++b.count;
    }
  }

  /// The points to draw, as PlotSeries takes them.
  [[nodiscard]] std::pair<std::vector<double>, std::vector<double>> points() const {
    if (bins_.empty()) return {x_, y_};
    std::vector<double> x, y;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (const Bin& b : bins_) {
      if (b.count > 0) {
        const bool low_first = b.low_t <= b.high_t;
        x.push_back(low_first ? b.low_t : b.high_t);
        y.push_back(low_first ? b.low_y : b.high_y);
        if (b.low_t != b.high_t) {
          x.push_back(low_first ? b.high_t : b.low_t);
          y.push_back(low_first ? b.high_y : b.low_y);
        }
      }
      if (b.gap) {
        x.push_back(nan);
        y.push_back(nan);
      }
    }
    return {std::move(x), std::move(y)};
  }

 private:
  struct Bin {
    double low_t{0}, low_y{0}, high_t{0}, high_y{0};
    std::size_t count{0};
    bool gap{false};
  };

  [[nodiscard]] std::size_t bin_of(double t) const {
    const double f = t / duration_s_ * static_cast<double>(bins_.size());
    if (!(f > 0.0)) return 0;
    return std::min(bins_.size() - 1, static_cast<std::size_t>(f));
  }

  // From the kept samples to the bins, for good.
  void pool() {
    bins_.resize(kMaxPlotPoints / 2);
    std::vector<double> x = std::move(x_), y = std::move(y_);
    x_ = {};
    y_ = {};
    for (std::size_t i = 0; i < x.size(); ++i) add(x[i], y[i]);
  }

  double duration_s_;
  std::vector<double> x_, y_;  // while there are few samples
  std::vector<Bin> bins_;      // after
};

/// The curves of the flight plots, gathered from the traced rows.
struct FlightPlotData {
  explicit FlightPlotData(double duration_s)
      : corrector_error(duration_s),
        baseline_error(duration_s),
        gps_error(duration_s),
        delta_hat{PlotCurve(duration_s), PlotCurve(duration_s), PlotCurve(duration_s)},
        delta{PlotCurve(duration_s), PlotCurve(duration_s), PlotCurve(duration_s)} {}

  PlotCurve corrector_error, baseline_error, gps_error;  // |.. - p| (m)
  std::array<PlotCurve, 3> delta_hat, delta;             // x, y, z (N)

  void add(const FlightSample& s) {
    const std::array<double, 3> p{s.state.x, s.state.y, s.state.z};
    auto distance = [&p](const std::array<double, 3>& a) {
      return std::hypot(a[0] - p[0], a[1] - p[1], a[2] - p[2]);
    };
    corrector_error.add(s.t, distance({s.xh1[0], s.xh1[1], s.xh1[2]}));
    baseline_error.add(s.t, distance(s.baseline));
    gps_error.add(s.t, distance({s.y1[0], s.y1[1], s.y1[2]}));
    for (std::size_t i = 0; i < 3; ++i) {
      delta_hat[i].add(s.t, s.delta_hat[i]);
      delta[i].add(s.t, s.delta[i]);
    }
  }

  static PlotSeries series(std::string label, const PlotCurve& curve) {
    auto [x, y] = curve.points();
    return {std::move(label), std::move(x), std::move(y)};
  }

  [[nodiscard]] PlotSpec position_plot(bool baseline) const {
    PlotSpec spec{"Position error", "t (s)", "error (m)", {}, true};
    spec.series.push_back(series("corrector |xh1 - p|", corrector_error));
    if (baseline) spec.series.push_back(series("Kalman |kf - p|", baseline_error));
    spec.series.push_back(series("GPS |y1 - p|", gps_error));
    return spec;
  }

  // One axis per plot: three noisy estimates over each other are unreadable. The truth is drawn
  // last, on top of the estimate.
  [[nodiscard]] PlotSpec uncertainty_plot(std::size_t axis) const {
    const std::string name = kPlotAxes[axis];
    PlotSpec spec{"Uncertainty force along " + name + ": estimate and truth",
                  "t (s)",
                  "force (N)",
                  {},
                  false};
    spec.series.push_back(series("delta_hat_" + name + " = m xh4", delta_hat[axis]));
    spec.series.push_back(series("delta_" + name + " (true)", delta[axis]));
    return spec;
  }
  static constexpr const char* kPlotAxes[] = {"x", "y", "z"};
};

void print_flight(std::ostream& out, const Run& run, const QuadrotorScenario& scenario,
                  const FlightResult& result, const std::optional<OutFolder>& folder) {
  const EstimatorSet& estimators = run.preset.estimators;
  const FlightMetrics& m = result.metrics;
  out << "decotune simulate: preset '" << run.preset.name << "', scenario '" << scenario.name
      << "' (quadrotor), seed " << run.seed << "\n"
      << format("  %g s of flight, plant at %g s steps", run.duration_s, scenario.plant_step_s)
      << format(", control and estimators at Ts = %g s (%g Hz), ", estimators.sample_period_s,
                1.0 / estimators.sample_period_s)
      << to_string(estimators.discretisation) << "\n"
      << format("  metrics over t >= %g s (%g control steps)\n", scenario.settle_after_s,
                static_cast<double>(m.position_error.count()));
  char line[200];
  out << "  per channel, err = estimate or reading - truth (x, y, z: m and N; psi, theta, phi: "
         "rad and N m):\n";
  decotune::c_snprintf(line, sizeof line, "  %-7s %16s %16s %16s %18s\n", "channel", "xh1 err RMS",
                       "xh1 err max", "y1 err RMS", "delta_hat err RMS");
  out << line;
  for (Channel c : kAllChannels) {
    const auto i = static_cast<std::size_t>(c);
    decotune::c_snprintf(line, sizeof line, "  %-7s %16.6g %16.6g %16.6g %18.6g\n",
                         std::string(to_string(c)).c_str(), m.estimate_error[i].rms(),
                         m.estimate_error[i].max_abs(), m.measurement_error[i].rms(),
                         m.uncertainty_error[i].rms());
    out << line;
  }
  decotune::c_snprintf(line, sizeof line, "  %-42s %12s %12s\n", "", "RMS", "max");
  out << line;
  auto row = [&](const char* name, const ErrorStats& s, const char* unit) {
    decotune::c_snprintf(line, sizeof line, "  %-42s %12.6g %12.6g  %s\n", name, s.rms(),
                         s.max_abs(), unit);
    out << line;
  };
  row("position error |p_hat - p| (corrector)", m.position_error, "m");
  row("GPS error |y1 - p|", m.gps_error, "m");
  if (scenario.baseline) row("Kalman baseline error |p_kf - p|", m.baseline_position_error, "m");
  row("tracking error |p - p_d|", m.tracking_error, "m");
  row("uncertainty error |delta_hat_p - delta_p|", m.uncertainty_norm_error, "N");
  decotune::c_snprintf(line, sizeof line, "  %-42s %12lld of the %lld control steps measured\n",
                       "steps with a rotor force clamped",
                       static_cast<long long>(m.saturated_steps),
                       static_cast<long long>(m.position_error.count()));
  out << line;
  if (m.position_settling_time_s) {
    decotune::c_snprintf(line, sizeof line, "  %-42s %12.6g s (band %g m)\n",
                         "position settling time", *m.position_settling_time_s,
                         scenario.position_tolerance_m);
  } else {
    decotune::c_snprintf(line, sizeof line, "  %-42s %12s   (band %g m)\n",
                         "position settling time", "not settled", scenario.position_tolerance_m);
  }
  out << line;
  if (folder) {
    out << "  trace: " << (folder->path() / "trace.csv").string()
        << ", plots: " << (folder->path() / "position_error.svg").string() << ", "
        << (folder->path() / "uncertainty_{x,y,z}.svg").string() << "\n";
  }
}

int simulate_quadrotor(const Run& run, const QuadrotorScenario& scenario, std::ostream& out,
                       std::ostream& err) {
  const SimulateArgs& args = run.args;
  const EstimatorSet& estimators = run.preset.estimators;
  // The flight runs every channel at once: there is no one channel to choose.
  if (!args.channel.empty()) {
    throw UsageError("--channel: expected no --channel with the quadrotor scenario '" +
                     scenario.name + "' (a flight runs every channel's estimators), got '" +
                     args.channel + "'");
  }

  FlightOptions options;
  options.seed = run.seed;
  options.duration_s = args.duration_s;
  options.trace_decimation = args.decimation;

  std::optional<OutFolder> folder;
  std::unique_ptr<presets::AtomicFile> trace_file;
  FlightPlotData plots(run.duration_s);
  if (!args.out_dir.empty()) {
    folder.emplace(args.out_dir);
    trace_file = std::make_unique<presets::AtomicFile>(folder->path() / "trace.csv");
    write_flight_trace_header(trace_file->stream());
    options.trace = [&stream = trace_file->stream(), &plots](const FlightSample& s) {
      write_flight_trace_row(stream, s);
      plots.add(s);
    };
  }

  const FlightResult result = simulate_flight(scenario, estimators, run.preset.control, options);
  const bool failed = result.status != SimulationStatus::kCompleted;

  nlohmann::json doc = {
      {"preset", run.preset.name},
      {"scenario", scenario.name},
      {"plant", run.plant},
      {"seed", options.seed},
      {"duration_s", run.duration_s},
      {"sample_period_s", estimators.sample_period_s},
      {"discretisation", to_string(estimators.discretisation)},
      {"status", to_string(result.status)},
      {"end_time_s", result.end_time_s},
      {"control_steps", result.control_steps},
      {"metrics", to_json(result.metrics)},
  };
  if (failed) doc["message"] = result.message;
  if (result.divergence) doc["diverged_at"] = divergence_json(*result.divergence);
  if (!scenario.uncertain.empty()) doc["draws"] = draws_json(scenario, options.seed);

  if (folder) {
    // Each file is written whole or not at all, and the run's files all or none
    // (presets::commit_all); the folder is kept once all are.
    const fs::path& dir = folder->path();
    std::array<std::unique_ptr<presets::AtomicFile>, 5> files;
    std::array<fs::path, 5> names{dir / "position_error.svg", dir / "uncertainty_x.svg",
                                  dir / "uncertainty_y.svg", dir / "uncertainty_z.svg",
                                  dir / "metrics.json"};
    for (std::size_t i = 0; i < files.size(); ++i) {
      files[i] = std::make_unique<presets::AtomicFile>(names[i]);
    }
    files[0]->stream() << render_svg(plots.position_plot(scenario.baseline.has_value()));
    for (std::size_t axis = 0; axis < 3; ++axis) {
      files[1 + axis]->stream() << render_svg(plots.uncertainty_plot(axis));
    }
    files[4]->stream() << doc.dump(2) << '\n';
    presets::AtomicFile* const run_files[] = {trace_file.get(), files[0].get(), files[1].get(),
                                              files[2].get(),   files[3].get(), files[4].get()};
    presets::commit_all(run_files);
    folder->keep();
  }

  if (args.json) {
    out << doc.dump(2) << '\n';
  } else {
    print_flight(out, run, scenario, result, folder);
  }
  if (failed) {
    err << "decotune: flight " << result.message << '\n';
    return kExitNegative;
  }
  return kExitOk;
}

/// Refuses a run beyond the simulator's work budget (kMaxSimulationEvents plant steps and
/// samples) before anything is made. The engine refuses it too, but in its own terms
/// ("duration_s, plant_step_s, the sensor rates and sample_period_s ask for ..."): here the
/// message names what asked for the run (--duration, --sample-period, or the duration_s of the
/// scenario file or preset) and the longest run, or the shortest Ts, the budget allows.
void check_work_budget(const SimulateArgs& args, const presets::Scenario& scenario, double ts,
                       double duration) {
  const auto* di = std::get_if<DoubleIntegratorScenario>(&scenario);
  const auto* quad = std::get_if<QuadrotorScenario>(&scenario);
  // Events per simulated second: plant steps and sensor samples, plus 1/Ts estimator steps.
  const double per_s =
      di != nullptr ? simulation_events(*di, ts, 1.0) : flight_events(*quad, ts, 1.0);
  if (per_s * duration <= kMaxSimulationEvents) return;
  const std::string name = presets::scenario_name(scenario);
  const std::string budget = " (decotune simulates at most " + text(kMaxSimulationEvents) +
                             " plant steps and samples a run; the " +
                             std::string(presets::plant_name(scenario)) + " scenario '" + name +
                             "' at Ts = " + text(ts) + " s takes " + text(per_s) +
                             " a simulated second)";
  const double longest = kMaxSimulationEvents / per_s;
  // The events are linear in 1/Ts: `others` a second come from the plant and the sensors.
  const double others = per_s - 1.0 / ts;
  const bool ts_to_blame = args.sample_period_s && kMaxSimulationEvents / duration > others;
  if (args.duration_s && !ts_to_blame) {
    throw UsageError("--duration: expected at most " + text(longest) + " s" + budget + ", got " +
                     text(duration) + " s");
  }
  if (ts_to_blame) {
    const double shortest = 1.0 / (kMaxSimulationEvents / duration - others);
    throw UsageError("--sample-period: expected at least " + text(shortest) + " s for " +
                     text(duration) + " s of the scenario" + budget + ", got " + text(ts) + " s");
  }
  // The duration is the scenario's own: --scenario's file, or the preset's scenario section.
  const std::string source = args.scenario.empty() ? args.preset : args.scenario;
  const std::string field = args.scenario.empty() ? "scenario.duration_s" : "duration_s";
  throw UsageError(source + ": " + field + ": expected at most " + text(longest) + " s" + budget +
                   ", got " + text(duration) + " s (or give a shorter --duration)");
}

}  // namespace

int run_simulate(const SimulateArgs& args, std::ostream& out, std::ostream& err) {
  require_positive(args.duration_s, "--duration", "a finite number of seconds > 0");
  require_positive(args.sample_period_s, "--sample-period", "a finite number of seconds > 0");
  if (args.decimation < 1) {
    throw UsageError("--decimation: expected an integer >= 1, got " +
                     std::to_string(args.decimation));
  }

  presets::Preset preset = presets::load_preset(args.preset);
  const presets::Scenario scenario =
      args.scenario.empty() ? preset.scenario : presets::load_scenario(args.scenario);
  EstimatorSet& estimators = preset.estimators;
  if (!args.discretisation.empty()) {
    const auto d = parse_discretisation(args.discretisation);
    if (!d) {
      throw UsageError("--discretisation: expected forward-euler, rk4 or semi-implicit, got '" +
                       args.discretisation + "'");
    }
    estimators.discretisation = *d;
  }
  if (args.sample_period_s) estimators.sample_period_s = *args.sample_period_s;
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&scenario);
      di != nullptr && !args.channel.empty()) {
    (void)scenario_channel_flag(args.channel, "--channel", *di, true);
  }

  // Either plant: a run that ends before the metrics window opens would report no error at all.
  const auto [scenario_duration, settle_after] = std::visit(
      [](const auto& s) {
        return std::pair{s.duration_s, s.settle_after_s};
      },
      scenario);
  const double duration = args.duration_s.value_or(scenario_duration);
  if (!(settle_after < duration)) {
    throw UsageError(
        "--duration / scenario.duration_s: expected more than the scenario's "
        "settle_after_s (" +
        text(settle_after) + " s), got " + text(duration) + " s: no sample would be measured");
  }

  check_work_budget(args, scenario, estimators.sample_period_s, duration);

  const Run run{args, preset, parse_seed(args.seed, "--seed"), duration,
                presets::plant_name(scenario)};
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&scenario)) {
    return simulate_double_integrator(run, *di, out, err);
  }
  return simulate_quadrotor(run, std::get<QuadrotorScenario>(scenario), out, err);
}

}  // namespace decotune::cli
