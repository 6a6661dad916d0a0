// decotune simulate: a preset's estimators on a scenario, metrics and an optional trace.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <variant>

#include "cli.hpp"
#include "commands.hpp"
#include "csv_trace.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/presets/atomic_file.hpp"
#include "decotune/presets/presets.hpp"
#include "json_output.hpp"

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

}  // namespace

int run_simulate(const SimulateArgs& args, std::ostream& out, std::ostream& err) {
  require_positive(args.duration_s, "--duration", "a finite number of seconds > 0");
  require_positive(args.sample_period_s, "--sample-period", "a finite number of seconds > 0");
  if (args.decimation < 1) throw UsageError("--decimation: expected an integer >= 1");

  presets::Preset preset = presets::load_preset(args.preset);
  const presets::Scenario loaded =
      args.scenario.empty() ? preset.scenario : presets::load_scenario(args.scenario);
  const auto* di = std::get_if<DoubleIntegratorScenario>(&loaded);
  if (di == nullptr) {
    throw UsageError(
        "--scenario: expected a double-integrator scenario (simulate does not fly quadrotor "
        "scenarios yet), got the quadrotor scenario '" +
        presets::scenario_name(loaded) + "'");
  }
  DoubleIntegratorScenario scenario = *di;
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
  if (!args.channel.empty()) {
    scenario.channel = parse_channel_flag(args.channel, "--channel");
  }

  const double duration = args.duration_s.value_or(scenario.duration_s);
  if (!(scenario.settle_after_s < duration)) {
    throw UsageError(
        "--duration / scenario.duration_s: expected more than the scenario's "
        "settle_after_s (" +
        text(scenario.settle_after_s) + " s), got " + text(duration) +
        " s: no sample would be measured");
  }

  SimulationOptions options;
  options.seed = parse_seed(args.seed, "--seed");
  options.duration_s = args.duration_s;
  options.trace_decimation = args.decimation;

  // A folder this run creates is removed again if the run fails before writing into it.
  struct CreatedFolder {
    fs::path path;
    bool keep = false;
    ~CreatedFolder() {
      std::error_code ignored;
      if (!keep && !path.empty()) fs::remove_all(path, ignored);
    }
  } created;
  std::unique_ptr<presets::AtomicFile> trace_file;
  if (!args.out_dir.empty()) {
    const fs::path dir(args.out_dir);
    std::error_code ec;
    // The outermost folder this run creates, so a failure can remove all it made.
    for (fs::path p = fs::absolute(dir, ec); !p.empty() && !fs::exists(p, ec);
         p = p.parent_path()) {
      created.path = p;
      if (p == p.parent_path()) break;
    }
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw UsageError(args.out_dir + ": --out: expected a folder that can be created or written" +
                       (ec ? ": " + ec.message() : std::string()));
    }
    trace_file = std::make_unique<presets::AtomicFile>(dir / "trace.csv");
    write_trace_header(trace_file->stream(), scenario.channel);
    options.trace = [&stream = trace_file->stream()](const TraceSample& s) {
      write_trace_row(stream, s);
    };
  }

  const SimulationResult result = simulate(scenario, estimators, options);
  const bool diverged = result.status == SimulationStatus::kDiverged;

  nlohmann::json doc = {
      {"preset", preset.name},
      {"scenario", scenario.name},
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

  if (trace_file) {
    trace_file->commit();
    presets::AtomicFile metrics_file(fs::path(args.out_dir) / "metrics.json");
    metrics_file.stream() << doc.dump(2) << '\n';
    metrics_file.commit();
    created.keep = true;
  }

  if (args.json) {
    out << doc.dump(2) << '\n';
  } else {
    const Metrics& m = result.metrics;
    const std::string p(position_unit(scenario.channel));
    out << "decotune simulate: preset '" << preset.name << "', scenario '" << scenario.name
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
    if (!args.out_dir.empty()) {
      out << "  trace: " << (fs::path(args.out_dir) / "trace.csv").string() << "\n";
    }
  }
  if (diverged) {
    err << "decotune: simulation " << result.message << '\n';
    return kExitNegative;
  }
  return kExitOk;
}

}  // namespace decotune::cli
