// decotune simulate: a preset's estimators on a scenario (the open-loop double integrator of one
// channel, or the closed-loop quadrotor flight of all six), metrics and an optional trace.
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
  std::snprintf(buffer, sizeof buffer, "%g", v);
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

namespace {
std::string format(const char* fmt, double a, double b) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

/// Writes `doc` to dir/metrics.json atomically.
void write_metrics(const fs::path& dir, const nlohmann::json& doc) {
  presets::AtomicFile metrics_file(dir / "metrics.json");
  metrics_file.stream() << doc.dump(2) << '\n';
  metrics_file.commit();
}

/// {"step", "t_s", "state": {name: value}} of a diverged run (a non-finite value is null).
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
  if (!args.channel.empty()) scenario.channel = parse_channel_flag(args.channel, "--channel");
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

  if (trace_file) {
    trace_file->commit();
    write_metrics(folder->path(), doc);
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
      std::snprintf(buffer, sizeof buffer, "  %-34s %12.6g %12.6g  %s\n", name, s.rms(),
                    s.max_abs(), unit.c_str());
      out << buffer;
    };
    char header[160];
    std::snprintf(header, sizeof header, "  %-34s %12s %12s\n", "", "RMS", "max");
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
        std::snprintf(buffer, sizeof buffer, "  %-34s %12.6g s (band %g %s)\n", name, *t, tol,
                      unit.c_str());
      } else {
        std::snprintf(buffer, sizeof buffer, "  %-34s %12s   (band %g %s)\n", name, "not settled",
                      tol, unit.c_str());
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

/// The curves of the flight plots, gathered from the traced rows.
struct FlightPlotData {
  std::vector<double> t;
  std::vector<double> corrector_error, baseline_error, gps_error;  // |.. - p| (m)
  std::array<std::vector<double>, 3> delta_hat, delta;             // x, y, z (N)

  void add(const FlightSample& s) {
    const std::array<double, 3> p{s.state.x, s.state.y, s.state.z};
    auto distance = [&p](const std::array<double, 3>& a) {
      return std::hypot(a[0] - p[0], a[1] - p[1], a[2] - p[2]);
    };
    t.push_back(s.t);
    corrector_error.push_back(distance({s.xh1[0], s.xh1[1], s.xh1[2]}));
    baseline_error.push_back(distance(s.baseline));
    gps_error.push_back(distance({s.y1[0], s.y1[1], s.y1[2]}));
    for (std::size_t i = 0; i < 3; ++i) {
      delta_hat[i].push_back(s.delta_hat[i]);
      delta[i].push_back(s.delta[i]);
    }
  }

  [[nodiscard]] PlotSpec position_plot(bool baseline) const {
    PlotSpec spec{"Position error", "t (s)", "error (m)", {}, true};
    spec.series.push_back({"corrector |xh1 - p|", t, corrector_error});
    if (baseline) spec.series.push_back({"Kalman |kf - p|", t, baseline_error});
    spec.series.push_back({"GPS |y1 - p|", t, gps_error});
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
    spec.series.push_back({"delta_hat_" + name + " = m xh4", t, delta_hat[axis]});
    spec.series.push_back({"delta_" + name + " (true)", t, delta[axis]});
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
  std::snprintf(line, sizeof line, "  %-7s %16s %16s %16s %18s\n", "channel", "xh1 err RMS",
                "xh1 err max", "y1 err RMS", "delta_hat err RMS");
  out << line;
  for (Channel c : kAllChannels) {
    const auto i = static_cast<std::size_t>(c);
    std::snprintf(line, sizeof line, "  %-7s %16.6g %16.6g %16.6g %18.6g\n",
                  std::string(to_string(c)).c_str(), m.estimate_error[i].rms(),
                  m.estimate_error[i].max_abs(), m.measurement_error[i].rms(),
                  m.uncertainty_error[i].rms());
    out << line;
  }
  std::snprintf(line, sizeof line, "  %-42s %12s %12s\n", "", "RMS", "max");
  out << line;
  auto row = [&](const char* name, const ErrorStats& s, const char* unit) {
    std::snprintf(line, sizeof line, "  %-42s %12.6g %12.6g  %s\n", name, s.rms(), s.max_abs(),
                  unit);
    out << line;
  };
  row("position error |p_hat - p| (corrector)", m.position_error, "m");
  row("GPS error |y1 - p|", m.gps_error, "m");
  if (scenario.baseline) row("Kalman baseline error |p_kf - p|", m.baseline_position_error, "m");
  row("tracking error |p - p_d|", m.tracking_error, "m");
  row("uncertainty error |delta_hat_p - delta_p|", m.uncertainty_norm_error, "N");
  std::snprintf(line, sizeof line, "  %-42s %12lld of the %lld control steps measured\n",
                "steps with a rotor force clamped", static_cast<long long>(m.saturated_steps),
                static_cast<long long>(m.position_error.count()));
  out << line;
  if (m.position_settling_time_s) {
    std::snprintf(line, sizeof line, "  %-42s %12.6g s (band %g m)\n", "position settling time",
                  *m.position_settling_time_s, scenario.position_tolerance_m);
  } else {
    std::snprintf(line, sizeof line, "  %-42s %12s   (band %g m)\n", "position settling time",
                  "not settled", scenario.position_tolerance_m);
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
  FlightPlotData plots;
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

  if (folder) {
    // Each file is written whole or not at all; the folder is kept once all are.
    presets::write_file_atomic(folder->path() / "position_error.svg",
                               render_svg(plots.position_plot(scenario.baseline.has_value())));
    for (std::size_t axis = 0; axis < 3; ++axis) {
      presets::write_file_atomic(
          folder->path() / ("uncertainty_" + std::string(FlightPlotData::kPlotAxes[axis]) + ".svg"),
          render_svg(plots.uncertainty_plot(axis)));
    }
    trace_file->commit();
    write_metrics(folder->path(), doc);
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

}  // namespace

int run_simulate(const SimulateArgs& args, std::ostream& out, std::ostream& err) {
  require_positive(args.duration_s, "--duration", "a finite number of seconds > 0");
  require_positive(args.sample_period_s, "--sample-period", "a finite number of seconds > 0");
  if (args.decimation < 1) throw UsageError("--decimation: expected an integer >= 1");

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
  if (!args.channel.empty() && std::holds_alternative<DoubleIntegratorScenario>(scenario)) {
    (void)parse_channel_flag(args.channel, "--channel");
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

  const Run run{args, preset, parse_seed(args.seed, "--seed"), duration,
                presets::plant_name(scenario)};
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&scenario)) {
    return simulate_double_integrator(run, *di, out, err);
  }
  return simulate_quadrotor(run, std::get<QuadrotorScenario>(scenario), out, err);
}

}  // namespace decotune::cli
