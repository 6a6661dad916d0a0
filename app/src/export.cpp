#include "export.hpp"

#include <cmath>
#include <cstdio>
#include <locale>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "commands.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/presets/atomic_file.hpp"
#include "out_folder.hpp"

#ifndef DECOTUNE_VERSION
#define DECOTUNE_VERSION "0.0.0"
#endif

namespace decotune::cli {

namespace {

/// DECO_<C> channel codes: angles cut to three letters so every name fits 16 characters.
const char* channel_code(Channel c) noexcept {
  switch (c) {
    case Channel::kX:
      return "X";
    case Channel::kY:
      return "Y";
    case Channel::kZ:
      return "Z";
    case Channel::kPsi:
      return "PSI";
    case Channel::kTheta:
      return "THE";
    case Channel::kPhi:
      return "PHI";
  }
  return "X";
}

/// The C header's channel names: the whole name, upper case.
std::string header_code(Channel c) {
  std::string s(to_string(c));
  for (char& ch : s) ch = static_cast<char>(ch - ('a' - 'A'));
  return s;
}

const char* scheme_macro(Discretisation d) noexcept {
  switch (d) {
    case Discretisation::kForwardEuler:
      return "DECO_FORWARD_EULER";
    case Discretisation::kRk4:
      return "DECO_RK4";
    case Discretisation::kSemiImplicit:
      return "DECO_SEMI_IMPLICIT";
  }
  return "DECO_SEMI_IMPLICIT";
}

int scheme_number(Discretisation d) noexcept {
  switch (d) {
    case Discretisation::kForwardEuler:
      return 0;
    case Discretisation::kRk4:
      return 1;
    case Discretisation::kSemiImplicit:
      return 2;
  }
  return 2;
}

/// The derived constants of deco_corrector_params_t, in double.
struct CorrectorConstants {
  double rho, c1, c2, inv_alpha, z_exp, z_star;
};
CorrectorConstants corrector_constants(const CorrectorParams& p, double ts) {
  const SignalCorrector c(p);
  const double a = p.alpha_c;
  CorrectorConstants k{c.rho(), c.c1(), c.c2(), 0.0, 0.0, 0.0};
  k.inv_alpha = a > 0.0 ? 1.0 / a : 0.0;
  k.z_exp = a < 1.0 ? 1.0 / (1.0 - a) : 0.0;
  k.z_star = (a > 0.0 && a < 1.0) ? std::pow(a * ts * k.c2, k.z_exp) : 0.0;
  return k;
}

/// The value rounded to float, as %.9g writes it in the C locale (reads back as the same float),
/// whatever the process locale.
std::string g9(double v) { return format_g(static_cast<double>(static_cast<float>(v)), 9); }

/// A string stream that writes numbers in the C locale whatever the global C++ locale.
std::ostringstream classic_stream() {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  return o;
}

/// The provenance comment's lines; `pow`, when given, is a line on the power function the C code
/// beside the file uses.
void provenance_lines(std::ostream& o, const ExportProvenance& p, const EstimatorSet& set,
                      const char* prefix, const char* pow = nullptr) {
  o << prefix << "decotune " << sanitise_comment(p.version) << '\n';
  o << prefix << "preset: " << sanitise_comment(p.preset_name) << " (from "
    << sanitise_comment(p.preset_source) << ", content hash FNV-1a 64 " << p.preset_hash << ")\n";
  o << prefix << "description: " << sanitise_comment(p.description) << '\n';
  o << prefix << "scenario: " << sanitise_comment(p.scenario) << '\n';
  if (!p.tuning.empty()) o << prefix << "tuning: " << sanitise_comment(p.tuning) << '\n';
  o << prefix << "discretisation: " << to_string(set.discretisation)
    << ", Ts = " << text(set.sample_period_s) << " s\n";
  if (pow != nullptr) o << prefix << "pow: " << pow << '\n';
  failed_rules_lines(o, p, prefix);
}

constexpr const char* kPowfLine =
    "powf of the C library (decotune export --fast-pow writes the estimators with deco_fast_powf)";
constexpr const char* kFastPowLine =
    "deco_fast_powf (exported with --fast-pow: decotune_estimators.c defines DECO_FAST_POW; "
    "relative error at most 7e-8 + 1.5e-9 |a|, docs/firmware.md section 2.2)";

}  // namespace

void failed_rules_lines(std::ostream& o, const ExportProvenance& p, const char* prefix) {
  if (p.failed_rules.empty()) {
    o << prefix << "rules: no error-severity rule of decotune check fails\n";
  } else {
    o << prefix << "EXPORTED WITH --force: failed error-severity rules:\n";
    for (const std::string& r : p.failed_rules) o << prefix << "  " << sanitise_comment(r) << '\n';
  }
}

std::string_view to_string(ExportFormat f) noexcept {
  switch (f) {
    case ExportFormat::kCHeader:
      return "c-header";
    case ExportFormat::kJson:
      return "json";
    case ExportFormat::kPx4Params:
      return "px4-params";
    case ExportFormat::kArduPilotParam:
      return "ardupilot-param";
    case ExportFormat::kPx4Module:
      return "px4-module";
    case ExportFormat::kArduPilotLibrary:
      return "ardupilot-library";
  }
  return "c-header";
}

bool writes_folder(ExportFormat f) noexcept {
  return f == ExportFormat::kPx4Module || f == ExportFormat::kArduPilotLibrary;
}

bool writes_c_code(ExportFormat f) noexcept {
  return f == ExportFormat::kCHeader || writes_folder(f);
}

std::string exported_estimators_c_text(bool fast_pow) {
  if (!fast_pow) return std::string(estimators_c_text());
  return "/* Exported by decotune with --fast-pow: the estimators' powers are computed by\n"
         " * deco_fast_powf below instead of powf (docs/firmware.md section 2.2). */\n"
         "#ifndef DECO_FAST_POW\n"
         "#define DECO_FAST_POW 1\n"
         "#endif\n\n" +
         std::string(estimators_c_text());
}

std::optional<ExportFormat> parse_export_format(std::string_view name) noexcept {
  for (auto f :
       {ExportFormat::kCHeader, ExportFormat::kJson, ExportFormat::kPx4Params,
        ExportFormat::kArduPilotParam, ExportFormat::kPx4Module, ExportFormat::kArduPilotLibrary}) {
    if (name == to_string(f)) return f;
  }
  return std::nullopt;
}

std::vector<std::string> failed_error_rules(const presets::Preset& preset) {
  analysis::RuleContext context;
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&preset.scenario)) {
    context = analysis::rule_context(*di);
  }
  const analysis::CheckReport report =
      analysis::check(preset.estimators, preset.tolerances, context);
  std::vector<std::string> failed;
  for (const analysis::Rule& r : report.rules) {
    if (r.passed || r.severity != analysis::Severity::kError) continue;
    failed.push_back(std::string(to_string(r.channel)) + " " + r.id + ": value " + text(r.value) +
                     ", expected " + r.relation + " " + text(r.threshold) + " (" + r.equation +
                     ")");
  }
  return failed;
}

std::string fnv1a64_hex(std::string_view text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buffer[17];
  decotune::c_snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

std::string sanitise_comment(std::string_view text) {
  std::string s;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    const char safe = (u >= 0x20 && u < 0x7f) ? c : ' ';
    if (!s.empty() && ((s.back() == '*' && safe == '/') || (s.back() == '/' && safe == '*') ||
                       (s.back() == '?' && safe == '?'))) {
      s += ' ';
    }
    s += safe;
  }
  if (s.size() > 240) s = s.substr(0, 237) + "...";
  return s;
}

std::string float_literal(double value) {
  const float f = static_cast<float>(value);
  // A value beyond float's range (z* of an alpha_c near 1: the semi-implicit corrector then
  // always takes its w-branch, as the engine does) is written as C99's INFINITY.
  if (std::isinf(f)) return f > 0.0f ? "INFINITY" : "(-INFINITY)";
  std::string s = g9(value);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

namespace {

// The derived constants the C code multiplies by must be finite floats: refuse a set whose
// constants overflow, naming the channel and the constant, before anything is written.
void require_float(double value, Channel ch, const char* estimator, const char* name) {
  if (std::isfinite(static_cast<float>(value))) return;
  throw std::invalid_argument("estimators: channel " + std::string(to_string(ch)) + " " +
                              estimator + ": the derived constant " + name + " = " + text(value) +
                              " is beyond float's range (about 3.4e38), so the firmware cannot "
                              "run this set; raise eps or lower the gains");
}

}  // namespace

std::string c_header_text(const EstimatorSet& set, const ExportProvenance& provenance,
                          bool fast_pow) {
  std::ostringstream o = classic_stream();
  o << "/* decotune_params.h: estimator parameters exported by decotune (docs/firmware.md).\n"
       " * Use with decotune_estimators.h / .c, written beside this file:\n"
       " *   static const deco_corrector_params_t cx = DECO_X_CORRECTOR;\n"
       " *   static deco_corrector_state_t sx = {0};\n"
       " *   deco_corrector_step(&cx, &sx, y1, y2, DECO_SAMPLE_PERIOD_S);\n"
       " *\n";
  provenance_lines(o, provenance, set, " * ", fast_pow ? kFastPowLine : kPowfLine);
  o << " */\n"
       "#ifndef DECOTUNE_PARAMS_H\n"
       "#define DECOTUNE_PARAMS_H\n\n"
       "#include <math.h> /* INFINITY, for a z* beyond float's range */\n\n"
       "#include \"decotune_estimators.h\"\n\n"
       "/* The estimators' sample period Ts (s); the derived z* below are computed for it. */\n"
       "#define DECO_SAMPLE_PERIOD_S "
    << float_literal(set.sample_period_s) << "\n\n";
  o << "/* deco_corrector_params_t: k1, k2, alpha_c, eps_c, rho, c1, c2, inv_alpha, z_exp, ts,\n"
       " * z_star, scheme. deco_observer_params_t: k3, k4, alpha_o, eps_o, d3, d4, p, scheme. */\n";
  const char* scheme = scheme_macro(set.discretisation);
  for (Channel ch : kAllChannels) {
    const ChannelEstimators& e = set[ch];
    const CorrectorParams& c = e.corrector;
    const ObserverParams& ob = e.observer;
    const CorrectorConstants k = corrector_constants(c, set.sample_period_s);
    const UncertaintyObserver observer(ob);
    const std::string code = header_code(ch);
    require_float(k.c1, ch, "corrector", "c1 = k1 eps_c^(rho-3)");
    require_float(k.c2, ch, "corrector", "c2 = k2 / eps_c^3");
    require_float(observer.d3(), ch, "observer", "d3 = k3 / eps_o^2");
    require_float(observer.d4(), ch, "observer", "d4 = k4 / eps_o");
    o << "\n/* channel " << to_string(ch) << " (" << position_unit(ch) << ") */\n";
    o << "#define DECO_" << code << "_CORRECTOR \\\n  { " << float_literal(c.k1) << ", "
      << float_literal(c.k2) << ", " << float_literal(c.alpha_c) << ", " << float_literal(c.eps_c)
      << ", \\\n    " << float_literal(k.rho) << ", " << float_literal(k.c1) << ", "
      << float_literal(k.c2) << ", \\\n    " << float_literal(k.inv_alpha) << ", "
      << float_literal(k.z_exp) << ", " << float_literal(set.sample_period_s) << ", "
      << float_literal(k.z_star) << ", " << scheme << " }\n";
    o << "#define DECO_" << code << "_OBSERVER \\\n  { " << float_literal(ob.k3) << ", "
      << float_literal(ob.k4) << ", " << float_literal(ob.alpha_o) << ", "
      << float_literal(ob.eps_o) << ", \\\n    " << float_literal(observer.d3()) << ", "
      << float_literal(observer.d4()) << ", " << float_literal(0.5 * (ob.alpha_o + 1.0)) << ", "
      << scheme << " }\n";
  }
  o << "\n#endif /* DECOTUNE_PARAMS_H */\n";
  return o.str();
}

std::string json_text(const EstimatorSet& set, const ExportProvenance& provenance) {
  using nlohmann::json;
  json channels = json::object();
  for (Channel ch : kAllChannels) {
    const ChannelEstimators& e = set[ch];
    const CorrectorConstants k = corrector_constants(e.corrector, set.sample_period_s);
    const UncertaintyObserver observer(e.observer);
    channels[std::string(to_string(ch))] = {{"corrector",
                                             {{"k1", e.corrector.k1},
                                              {"k2", e.corrector.k2},
                                              {"alpha_c", e.corrector.alpha_c},
                                              {"eps_c", e.corrector.eps_c},
                                              {"rho", k.rho},
                                              {"c1", k.c1},
                                              {"c2", k.c2},
                                              {"z_star", k.z_star}}},
                                            {"observer",
                                             {{"k3", e.observer.k3},
                                              {"k4", e.observer.k4},
                                              {"alpha_o", e.observer.alpha_o},
                                              {"eps_o", e.observer.eps_o},
                                              {"d3", observer.d3()},
                                              {"d4", observer.d4()},
                                              {"p", 0.5 * (e.observer.alpha_o + 1.0)}}}};
  }
  const json doc = {{"decotune_version", provenance.version},
                    {"preset", provenance.preset_name},
                    {"preset_source", provenance.preset_source},
                    {"preset_hash_fnv1a64", provenance.preset_hash},
                    {"scenario", provenance.scenario},
                    {"discretisation", to_string(set.discretisation)},
                    {"sample_period_s", set.sample_period_s},
                    {"failed_rules", provenance.failed_rules},
                    {"channels", channels}};
  return doc.dump(2) + "\n";
}

namespace {
/// An open end of a physical range as the closed bound the flight stacks take.
constexpr double kOpenEnd = 1e-6;

FlightParam gain(std::string name, double value, Channel ch, const char* estimator,
                 const char* symbol, const char* role) {
  FlightParam p{std::move(name), value, false};
  p.display_name =
      std::string("Channel ") + std::string(to_string(ch)) + " " + estimator + " gain " + symbol;
  p.description = std::string("The ") + estimator + "'s " + role + " gain " + symbol +
                  " of channel " + std::string(to_string(ch)) + " (" +
                  std::string(position_unit(ch)) + "), > 0.";
  p.min = kOpenEnd;
  return p;
}

FlightParam fraction(std::string name, double value, Channel ch, const char* estimator,
                     const char* symbol, const char* role) {
  FlightParam p{std::move(name), value, false};
  p.display_name =
      std::string("Channel ") + std::string(to_string(ch)) + " " + estimator + " " + symbol;
  p.description = std::string("The ") + estimator + "'s " + role + " " + symbol + " of channel " +
                  std::string(to_string(ch)) + ", in (0, 1).";
  p.min = kOpenEnd;
  p.max = 1.0 - kOpenEnd;
  return p;
}

/// Refuses a name the flight stacks cannot store, naming it (none of flight_params' does).
void require_name_fits(const FlightParam& p) {
  if (p.name.size() <= kMaxFlightParamName && p.name.starts_with(kArduPilotGroupPrefix)) return;
  throw std::invalid_argument("parameter " + p.name + ": expected a name of at most " +
                              std::to_string(kMaxFlightParamName) +
                              " characters starting with DECO_ (PX4 and ArduPilot store 16), got " +
                              std::to_string(p.name.size()));
}
}  // namespace

std::vector<FlightParam> flight_params(const EstimatorSet& set) {
  std::vector<FlightParam> out;
  FlightParam ts{"DECO_TS", set.sample_period_s, false};
  ts.display_name = "Estimator sample period";
  ts.description =
      "Ts: the period the estimators are stepped at and the derived constants are computed "
      "for, > 0. decotune's tuning and checks hold for this period only.";
  ts.unit = "s";
  ts.min = kOpenEnd;
  out.push_back(ts);
  FlightParam scheme{"DECO_SCHEME", static_cast<double>(scheme_number(set.discretisation)), true};
  scheme.display_name = "Estimator discretisation";
  scheme.description =
      "How the estimators' differential equations are stepped: 0 forward Euler, 1 RK4, 2 "
      "semi-implicit (backward Euler).";
  scheme.min = 0.0;
  scheme.max = 2.0;
  out.push_back(scheme);
  for (Channel ch : kAllChannels) {
    const ChannelEstimators& e = set[ch];
    const std::string p = std::string("DECO_") + channel_code(ch) + "_";
    out.push_back(gain(p + "K1", e.corrector.k1, ch, "corrector", "k1", "position-error"));
    out.push_back(gain(p + "K2", e.corrector.k2, ch, "corrector", "k2", "velocity-error"));
    out.push_back(fraction(p + "ALPHA_C", e.corrector.alpha_c, ch, "corrector", "alpha_c",
                           "fractional exponent"));
    out.push_back(
        fraction(p + "EPS_C", e.corrector.eps_c, ch, "corrector", "eps_c", "time-scale parameter"));
    out.push_back(gain(p + "K3", e.observer.k3, ch, "observer", "k3", "velocity-error"));
    out.push_back(gain(p + "K4", e.observer.k4, ch, "observer", "k4", "uncertainty"));
    out.push_back(fraction(p + "ALPHA_O", e.observer.alpha_o, ch, "observer", "alpha_o",
                           "fractional exponent"));
    out.push_back(
        fraction(p + "EPS_O", e.observer.eps_o, ch, "observer", "eps_o", "time-scale parameter"));
  }
  for (const FlightParam& fp : out) require_name_fits(fp);
  return out;
}

std::string px4_params_text(const EstimatorSet& set, const ExportProvenance& provenance,
                            int vehicle_id) {
  if (vehicle_id < kMinVehicleId || vehicle_id > kMaxVehicleId) {
    throw std::invalid_argument("vehicle id: expected a MAVLink system id in [1, 255], got " +
                                std::to_string(vehicle_id));
  }
  std::ostringstream o = classic_stream();
  o << "# Onboard parameters for Vehicle " << vehicle_id
    << ", exported by decotune (docs/firmware.md)\n";
  provenance_lines(o, provenance, set, "# ");
  o << "#\n# Vehicle-Id Component-Id Name Value Type\n";
  for (const FlightParam& p : flight_params(set)) {
    o << vehicle_id << "\t1\t" << p.name << '\t'
      << (p.integer ? std::to_string(static_cast<int>(p.value)) : g9(p.value)) << '\t'
      << (p.integer ? 6 : 9) << '\n';
  }
  return o.str();
}

std::string ardupilot_param_text(const EstimatorSet& set, const ExportProvenance& provenance) {
  std::ostringstream o = classic_stream();
  o << "# ArduPilot parameters exported by decotune (docs/firmware.md)\n";
  provenance_lines(o, provenance, set, "# ");
  for (const FlightParam& p : flight_params(set)) {
    o << p.name << ',' << (p.integer ? std::to_string(static_cast<int>(p.value)) : g9(p.value))
      << '\n';
  }
  return o.str();
}

ExportProvenance export_provenance(const presets::Preset& preset, std::string preset_source) {
  return {DECOTUNE_VERSION,
          preset.name,
          std::move(preset_source),
          preset.description,
          fnv1a64_hex(presets::to_yaml(preset)),
          presets::scenario_name(preset.scenario),
          failed_error_rules(preset),
          {}};
}

bool export_refused(const ExportProvenance& provenance, bool force) noexcept {
  return !force && !provenance.failed_rules.empty();
}

namespace {
namespace fs = std::filesystem;
constexpr const char* kImplementationH = "decotune_estimators.h";
constexpr const char* kImplementationC = "decotune_estimators.c";
}  // namespace

std::string export_target_problem(ExportFormat format, const fs::path& target) {
  if (target.empty()) {
    return writes_folder(format) ? "expected a folder, got ''" : "expected a file name, got ''";
  }
  std::error_code ec;
  if (writes_folder(format)) {
    if (fs::exists(target, ec) && !fs::is_directory(target, ec)) {
      return "expected a folder, got the file '" + target.string() + "'";
    }
    return {};
  }
  if (!target.has_filename() || fs::is_directory(target, ec)) {
    return "expected a file name, got the folder '" + target.string() + "'";
  }
  if (format == ExportFormat::kCHeader &&
      (target.filename() == kImplementationH || target.filename() == kImplementationC)) {
    return "expected a name other than " + target.filename().string() +
           ", which the export writes beside the parameter header";
  }
  return {};
}

std::vector<ExportFile> export_files(const EstimatorSet& set, const ExportProvenance& provenance,
                                     ExportFormat format, const fs::path& target,
                                     const ExportOptions& options) {
  if (format != ExportFormat::kPx4Params && options.vehicle_id != ExportOptions{}.vehicle_id) {
    throw std::invalid_argument("vehicle id: expected none with the format " +
                                std::string(to_string(format)) +
                                " (only a px4-params file names the vehicle)");
  }
  if (options.fast_pow && !writes_c_code(format)) {
    throw std::invalid_argument("fast pow: expected none with the format " +
                                std::string(to_string(format)) +
                                " (it writes no C code; c-header, px4-module and "
                                "ardupilot-library do)");
  }
  const std::string estimators_c = exported_estimators_c_text(options.fast_pow);
  std::vector<ExportFile> files;
  switch (format) {
    case ExportFormat::kCHeader:
      files.push_back({target.parent_path() / kImplementationH, std::string(estimators_h_text())});
      files.push_back({target.parent_path() / kImplementationC, estimators_c});
      files.push_back({target, c_header_text(set, provenance, options.fast_pow)});
      break;
    case ExportFormat::kJson:
      files.push_back({target, json_text(set, provenance)});
      break;
    case ExportFormat::kPx4Params:
      files.push_back({target, px4_params_text(set, provenance, options.vehicle_id)});
      break;
    case ExportFormat::kArduPilotParam:
      files.push_back({target, ardupilot_param_text(set, provenance)});
      break;
    case ExportFormat::kPx4Module:
      // The C header's derived constants are what the module's _init calls compute at run
      // time; the same check refuses a set whose constants overflow float.
      (void)c_header_text(set, provenance);
      files.push_back({target / kImplementationH, std::string(estimators_h_text())});
      files.push_back({target / kImplementationC, estimators_c});
      files.push_back({target / "CMakeLists.txt", px4_module_cmake_text()});
      files.push_back({target / "Kconfig", px4_module_kconfig_text()});
      files.push_back({target / "decotune_module.cpp", px4_module_cpp_text(set, provenance)});
      files.push_back({target / "module.yaml", px4_module_yaml_text(set, provenance)});
      break;
    case ExportFormat::kArduPilotLibrary:
      (void)c_header_text(set, provenance);
      // ArduPilot's build compiles a library's .cpp files only: the C99 source goes in as
      // C++ (it is written to compile as both).
      files.push_back({target / kImplementationH, std::string(estimators_h_text())});
      files.push_back({target / "decotune_estimators.cpp", estimators_c});
      files.push_back({target / "AP_Decotune.h", ardupilot_library_h_text(set, provenance)});
      files.push_back({target / "AP_Decotune.cpp", ardupilot_library_cpp_text(set, provenance)});
      break;
  }
  return files;
}
void write_all_or_none(const std::vector<ExportFile>& files) {
  std::vector<std::unique_ptr<presets::AtomicFile>> pending;
  std::vector<presets::AtomicFile*> order;
  for (const ExportFile& f : files) {
    pending.push_back(std::make_unique<presets::AtomicFile>(f.path));
    pending.back()->stream() << f.text;
    order.push_back(pending.back().get());
  }
  presets::commit_all(order);
}

namespace {
std::string refusal_text(const std::vector<std::string>& failed_rules) {
  std::string s = "refusing to export a set that fails " + std::to_string(failed_rules.size()) +
                  " error-severity rule(s):";
  for (std::size_t i = 0; i < failed_rules.size(); ++i) s += (i ? "; " : " ") + failed_rules[i];
  return s;
}
}  // namespace

ExportRefused::ExportRefused(std::vector<std::string> failed_rules)
    : std::runtime_error(refusal_text(failed_rules)), failed_rules_(std::move(failed_rules)) {}

std::vector<fs::path> export_set(const EstimatorSet& set, const ExportProvenance& provenance,
                                 ExportFormat format, const fs::path& target, bool force,
                                 const ExportOptions& options) {
  if (const std::string problem = export_target_problem(format, target); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  if (export_refused(provenance, force)) throw ExportRefused(provenance.failed_rules);
  const std::vector<ExportFile> files = export_files(set, provenance, format, target, options);

  // All or nothing: the folder (if this export creates it) goes again on failure, every file is
  // written to a temporary file first, and a file this export created is removed when a later
  // one cannot be committed.
  const fs::path parent = writes_folder(format) ? target : target.parent_path();
  OutFolder folder(parent.empty() ? std::string(".") : parent.string());
  write_all_or_none(files);
  folder.keep();
  std::vector<fs::path> written;
  for (const ExportFile& f : files) written.push_back(f.path);
  return written;
}

}  // namespace decotune::cli
