// decotune plot: the workbench's figures rendered headless to PNG or PDF, as the window shows
// them (the same figures, drawn by the same renderer).
#include <QApplication>
#include <QCoreApplication>
#include <QTemporaryDir>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/qt/figure_view.hpp"
#include "decotune/workbench/workbench.hpp"
#include "out_folder.hpp"

namespace decotune::cli {

namespace fs = std::filesystem;

namespace {

constexpr int kMinSize = 100;
constexpr int kMaxSize = 10000;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string figure_list() {
  std::string list;
  for (const std::string& id : workbench::figure_ids()) list += (list.empty() ? "" : ", ") + id;
  return list;
}

/// The figures --figure names: every one for "all".
std::vector<std::string> requested_figures(const std::string& figure) {
  const std::vector<std::string>& ids = workbench::figure_ids();
  if (figure == "all") return ids;
  if (std::find(ids.begin(), ids.end(), figure) != ids.end()) return {figure};
  std::vector<std::string> candidates = ids;
  candidates.emplace_back("all");
  const std::string guess = presets::did_you_mean(figure, candidates);
  throw UsageError("--figure: expected all or one of " + figure_list() + ", got '" + figure + "'" +
                   (guess.empty() ? std::string() : " (did you mean '" + guess + "'?)"));
}

/// --format, or for one figure without it the extension of --out (.pdf: PDF), else PNG. A file
/// name whose extension says the other format is refused rather than written mislabelled.
qt::ImageFormat image_format(const PlotArgs& args, bool one_file) {
  const std::string ext = one_file ? lower(fs::path(args.out).extension().string()) : "";
  std::string format = args.format;
  if (format.empty()) format = ext == ".pdf" ? "pdf" : "png";
  if (format != "png" && format != "pdf") {
    throw UsageError("--format: expected png or pdf, got '" + args.format + "'");
  }
  if ((ext == ".png" || ext == ".pdf") && ext != "." + format) {
    throw UsageError("--out: expected a file name ending in ." + format + " for --format " +
                     format + ", got '" + args.out + "'");
  }
  return format == "pdf" ? qt::ImageFormat::kPdf : qt::ImageFormat::kPng;
}

void require_size(int v, const char* flag) {
  if (v < kMinSize || v > kMaxSize) {
    throw UsageError(std::string(flag) + ": expected an integer in [" + std::to_string(kMinSize) +
                     ", " + std::to_string(kMaxSize) + "] (pixels for png, points for pdf), got " +
                     std::to_string(v));
  }
}

/// The scenario the plots simulate: --scenario's, or the preset's; the workbench runs one
/// channel open loop, so a quadrotor flight is refused.
DoubleIntegratorScenario plot_scenario(const PlotArgs& args, const presets::Preset& preset) {
  const presets::Scenario scenario =
      args.scenario.empty() ? preset.scenario : presets::load_scenario(args.scenario);
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&scenario)) return *di;
  const std::string expected =
      "expected a double-integrator scenario (step, gps-large-error or a scenario file with "
      "plant: double-integrator)";
  const std::string why = ": the plots show one channel simulated open loop";
  const std::string& name = presets::scenario_name(scenario);
  if (args.scenario.empty()) {
    throw UsageError(args.preset + ": scenario: " + expected +
                     ", got the preset's quadrotor scenario '" + name + "'" + why +
                     " (choose one with --scenario)");
  }
  throw UsageError("--scenario: " + expected + ", got the quadrotor scenario '" + name + "'" + why);
}

/// One parameter set's results: the live stage and, when a figure needs it, the extended one.
struct Results {
  std::string tag;  ///< the preset's name, as the overlay labels its curves
  workbench::LiveResult live;
  std::optional<workbench::ExtendedResult> extended;
};

Results compute(const workbench::Request& request, const std::string& tag,
                const std::string& source, bool extended) {
  try {
    Results r{tag, workbench::compute_live(request), std::nullopt};
    if (extended) r.extended = workbench::compute_extended(request);
    return r;
  } catch (const std::invalid_argument& e) {
    throw UsageError(source + ": " + e.what());
  }
}

workbench::Figure figure_of(const std::string& id, const Results& r) {
  return workbench::make_figure(id, r.live, r.extended ? &*r.extended : nullptr);
}

/// The QApplication the renderer needs: a new one, on the offscreen platform without a display,
/// unless the program has one already.
std::unique_ptr<QApplication> ensure_application() {
  if (QCoreApplication::instance() != nullptr) {
    if (qobject_cast<QApplication*>(QCoreApplication::instance()) == nullptr) {
      throw std::logic_error("decotune plot: needs a QApplication, the program runs another");
    }
    return nullptr;
  }
  qt::choose_platform();
  static int argc = 1;
  static char name[] = "decotune";
  static char* argv[] = {name, nullptr};
  return std::make_unique<QApplication>(argc, argv);
}

/// save_figure, with a failure reported against --out.
void save(const workbench::Figure& figure, const fs::path& path, qt::ImageFormat format,
          const PlotArgs& args) {
  try {
    qt::save_figure(figure, path, format, args.width, args.height);
  } catch (const std::runtime_error& e) {
    throw UsageError("--out: " + std::string(e.what()));
  }
}

}  // namespace

int run_plot(const PlotArgs& args, std::ostream& out, std::ostream& err) {
  // Every flag is checked before anything is computed or written.
  const std::vector<std::string> ids = requested_figures(args.figure);
  const bool one_file = args.figure != "all";
  if (args.out.empty()) {
    throw UsageError(std::string("--out: expected ") +
                     (one_file ? "a file name" : "a folder for --figure all") + ", got ''");
  }
  const fs::path target(args.out);
  std::error_code ec;
  if (one_file && (!target.has_filename() || fs::is_directory(target, ec))) {
    throw UsageError("--out: expected a file name for --figure " + args.figure +
                     ", got the folder '" + args.out + "'");
  }
  if (!one_file && fs::exists(target, ec) && !fs::is_directory(target, ec)) {
    throw UsageError("--out: expected a folder for --figure all, got the file '" + args.out + "'");
  }
  const qt::ImageFormat format = image_format(args, one_file);
  const char* const ext = format == qt::ImageFormat::kPdf ? ".pdf" : ".png";
  require_size(args.width, "--width");
  require_size(args.height, "--height");
  require_positive(args.corrector_amplitude, "--corrector-amplitude",
                   "a finite amplitude A_c1 > 0 (m or rad)");
  require_positive(args.observer_amplitude, "--observer-amplitude",
                   "a finite amplitude A_o > 0 (m/s or rad/s)");
  const std::uint64_t seed = parse_seed(args.seed, "--seed");

  const presets::Preset preset = presets::load_preset(args.preset);
  const DoubleIntegratorScenario scenario = plot_scenario(args, preset);
  std::optional<presets::Preset> compared;
  if (!args.compare.empty()) compared = presets::load_preset(args.compare);

  // The output place is made before the work, so that a bad --out fails at once; what this
  // run creates goes again if anything below fails. For `all`, every figure is rendered into a
  // temporary folder inside --out and only then moved into place (all or nothing); a figure
  // moved in by this run is removed again if a later move fails.
  const fs::path parent = one_file ? target.parent_path() : target;
  OutFolder folder(parent.empty() ? std::string(".") : parent.string());
  std::optional<QTemporaryDir> staging;
  if (!one_file) {
    staging.emplace(QString::fromStdString((folder.path() / ".decotune-plot-XXXXXX").string()));
    if (!staging->isValid()) {
      throw UsageError("--out: cannot write into the folder '" + args.out +
                       "': " + staging->errorString().toStdString());
    }
  }

  const bool extended = std::any_of(ids.begin(), ids.end(), workbench::needs_extended);
  // Both sets on the same scenario, seed and amplitudes; each judged by its own tolerances.
  auto request_for = [&](const presets::Preset& p) {
    workbench::Request r;
    r.estimators = p.estimators;
    r.tolerances = p.tolerances;
    r.scenario = scenario;
    r.seed = seed;
    r.corrector_amplitude =
        args.corrector_amplitude.value_or(preset.tolerances.corrector_amplitude);
    r.observer_amplitude = args.observer_amplitude.value_or(preset.tolerances.observer_amplitude);
    return r;
  };
  // A refusal may come from the preset or from --scenario's file (a 1e9 s scenario): name both.
  const std::string on_scenario = args.scenario.empty() ? "" : " on --scenario " + args.scenario;
  const Results primary =
      compute(request_for(preset), preset.name, args.preset + on_scenario, extended);
  std::optional<Results> other;
  if (compared) {
    other = compute(request_for(*compared), compared->name, args.compare + on_scenario, extended);
  }

  for (const Results* r : {&primary, other ? &*other : static_cast<const Results*>(nullptr)}) {
    if (r != nullptr && r->live.simulation.status == SimulationStatus::kDiverged) {
      err << "decotune: warning: " << r->tag << ": the simulation " << r->live.simulation.message
          << "; the time plots end there\n";
    }
  }

  std::vector<workbench::Figure> figures;
  for (const std::string& id : ids) {
    workbench::Figure f = figure_of(id, primary);
    if (other) f = workbench::overlay(std::move(f), figure_of(id, *other), primary.tag, other->tag);
    figures.push_back(std::move(f));
  }

  const std::unique_ptr<QApplication> app = ensure_application();

  if (one_file) {
    save(figures.front(), target, format, args);
    folder.keep();
    out << "wrote " << target.string() << '\n';
    return kExitOk;
  }

  const fs::path staged(staging->path().toStdString());
  std::vector<fs::path> written;
  for (const workbench::Figure& f : figures) {
    save(f, staged / (f.id + ext), format, args);
    written.push_back(folder.path() / (f.id + ext));
  }
  std::vector<fs::path> created;
  for (const fs::path& path : written) {
    const bool existed = fs::exists(path, ec);
    fs::rename(staged / path.filename(), path, ec);
    if (ec) {
      const std::string why = ec.message();
      for (const fs::path& p : created) fs::remove(p, ec);
      throw UsageError("--out: cannot write '" + path.string() + "': " + why);
    }
    if (!existed) created.push_back(path);
  }
  folder.keep();
  for (const fs::path& path : written) out << "wrote " << path.string() << '\n';
  return kExitOk;
}

}  // namespace decotune::cli
