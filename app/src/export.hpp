#pragma once
// The exporters of `decotune export` (docs/firmware.md): a parameter set as a C header for the
// reference C99 implementation under firmware/, as JSON, as a PX4 (QGroundControl) .params file,
// as an ArduPilot .param file, and as the PX4 module and ArduPilot library that declare those
// parameters (export_flight_stacks.cpp); and the export itself, all files or none, which
// `decotune export` and the workbench's export dialog both run. Every number is written in the
// C locale whatever the process locale.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "decotune/engine/parameters.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {

enum class ExportFormat {
  kCHeader,
  kJson,
  kPx4Params,
  kArduPilotParam,
  kPx4Module,        ///< a folder: a PX4 module declaring the DECO_* parameters
  kArduPilotLibrary  ///< a folder: an ArduPilot library with the DECO_* AP_Param group
};
/// "c-header", "json", "px4-params", "ardupilot-param", "px4-module", "ardupilot-library".
std::string_view to_string(ExportFormat f) noexcept;
std::optional<ExportFormat> parse_export_format(std::string_view name) noexcept;
/// Whether `--out` names the folder the export writes its files into (px4-module,
/// ardupilot-library) rather than a file.
[[nodiscard]] bool writes_folder(ExportFormat f) noexcept;
/// Whether the export writes the reference C implementation (decotune_estimators.h and .c, or
/// .cpp for ardupilot-library): c-header, px4-module and ardupilot-library.
[[nodiscard]] bool writes_c_code(ExportFormat f) noexcept;

/// What an export writes beyond the set itself.
struct ExportOptions {
  /// The MAVLink system id of the vehicle a px4-params file is for (its Vehicle-Id column),
  /// 1..255.
  int vehicle_id = 1;
  /// The estimators' powers by deco_fast_powf instead of powf (docs/firmware.md section 2.2):
  /// the decotune_estimators.c written starts with `#define DECO_FAST_POW 1`. For the formats
  /// that write the C code only (writes_c_code).
  bool fast_pow = false;
};
/// The MAVLink system ids: 1..255 (0 is the broadcast id, no vehicle has it).
inline constexpr int kMinVehicleId = 1;
inline constexpr int kMaxVehicleId = 255;

/// Where an exported set comes from, for the comments of the header and the JSON document.
struct ExportProvenance {
  std::string version;        ///< decotune's
  std::string preset_name;    ///< the preset's `name`
  std::string preset_source;  ///< what --preset said (a name or a path)
  std::string description;    ///< the preset's description
  std::string preset_hash;    ///< fnv1a64_hex(to_yaml(preset))
  std::string scenario;       ///< the preset's scenario name
  /// Error-severity rules the set fails (exported with --force), one line each.
  std::vector<std::string> failed_rules;
  /// How the set was obtained when a tuning run wrote it (costs before and after, constraints
  /// violated at the result); empty for a plain export.
  std::string tuning;
};

/// The error-severity rules of decotune check the preset's set fails, one line each:
/// "x corrector.range.k1: value 0, expected > 0 (section 4.3)".
std::vector<std::string> failed_error_rules(const presets::Preset& preset);

/// FNV-1a, 64 bit, of the bytes of `text`, as 16 lowercase hex digits.
std::string fnv1a64_hex(std::string_view text);

/// `text` made safe for a C block comment on one line: every byte outside printable ASCII
/// becomes a space (no newline can start a directive), "*/" becomes "* /" and "/*" "/ *" (no
/// comment ends or nests), "??" becomes "? ?" (no trigraph), and it is cut to 240 characters.
std::string sanitise_comment(std::string_view text);

/// The provenance's rule verdict as comment lines starting with `prefix`: that no error rule
/// fails, or (exported with --force) the failed rules, one a line.
void failed_rules_lines(std::ostream& o, const ExportProvenance& p, const char* prefix);

/// A float literal C and C++ read back as the same float: the value rounded to float, printed
/// with %.9g, with ".0" where it would otherwise be an integer, and the suffix f ("30.0f").
std::string float_literal(double value);

/// The parameter header: include guards, `#include "decotune_estimators.h"`, the provenance
/// (with which power function the estimators beside it use: powf, or deco_fast_powf when
/// `fast_pow`), DECO_SAMPLE_PERIOD_S and per channel DECO_<C>_CORRECTOR and DECO_<C>_OBSERVER
/// (initialisers of deco_corrector_params_t and deco_observer_params_t, derived constants
/// computed in double).
std::string c_header_text(const EstimatorSet& set, const ExportProvenance& provenance,
                          bool fast_pow = false);

/// The set as one JSON document: provenance, Ts, discretisation and per channel the paper's
/// parameters and the derived constants.
std::string json_text(const EstimatorSet& set, const ExportProvenance& provenance);

/// One flight-stack parameter. Names follow DECO_<C>_<P>, at most 16 characters: C in X, Y, Z,
/// PSI, THE, PHI; P in K1, K2, ALPHA_C, EPS_C (corrector) and K3, K4, ALPHA_O, EPS_O (observer);
/// beside them DECO_TS (s) and DECO_SCHEME (0 forward Euler, 1 RK4, 2 semi-implicit).
struct FlightParam {
  std::string name;
  double value;
  bool integer;  ///< DECO_SCHEME; every other one is a REAL32
  // What the PX4 module.yaml and ArduPilot's parameter docs say of it.
  std::string display_name = {};  ///< a few words ("Channel x corrector gain k1")
  std::string description = {};   ///< one or two sentences, with the physical range
  std::string unit = {};          ///< "s" for DECO_TS; empty for a dimensionless one
  /// The physical range as closed bounds the flight stacks accept: an open end (k > 0,
  /// alpha in (0, 1)) is written 1e-6 inside it. No upper bound for k and Ts.
  double min = 0.0;
  std::optional<double> max = {};
};
std::vector<FlightParam> flight_params(const EstimatorSet& set);

/// The longest parameter name PX4 and ArduPilot store (16 characters, the group prefix
/// DECO_ included); every name flight_params returns fits (export_files checks it).
inline constexpr std::size_t kMaxFlightParamName = 16;
/// The ArduPilot group's key prefix: the names in its var_info table are the rest of the name.
inline constexpr std::string_view kArduPilotGroupPrefix = "DECO_";

/// QGroundControl's parameter file: a comment header, `# Vehicle-Id Component-Id Name Value
/// Type`, then `ID\t1\tNAME\tVALUE\tTYPE` rows (ID the vehicle id, type 9 REAL32, 6 INT32).
std::string px4_params_text(const EstimatorSet& set, const ExportProvenance& provenance,
                            int vehicle_id = 1);
/// ArduPilot's parameter file: `#` comments, then `NAME,VALUE` lines.
std::string ardupilot_param_text(const EstimatorSet& set, const ExportProvenance& provenance);

/// The PX4 module: module.yaml (the DECO_* parameters: type, default = the exported value,
/// min/max, unit, descriptions, group decotune), CMakeLists.txt (px4_add_module), Kconfig and
/// decotune_module.cpp (ModuleParams / DEFINE_PARAMETERS into the params structs, the reference
/// step on a work queue).
std::string px4_module_yaml_text(const EstimatorSet& set, const ExportProvenance& provenance);
std::string px4_module_cmake_text();
std::string px4_module_kconfig_text();
std::string px4_module_cpp_text(const EstimatorSet& set, const ExportProvenance& provenance);
/// The ArduPilot library AP_Decotune: the class with one AP_Float (AP_Int8 for the scheme) per
/// parameter and its var_info table of AP_GROUPINFO entries with their @Param docs.
std::string ardupilot_library_h_text(const EstimatorSet& set, const ExportProvenance& provenance);
std::string ardupilot_library_cpp_text(const EstimatorSet& set, const ExportProvenance& provenance);

/// firmware/decotune_estimators.h and .c as compiled in.
std::string_view estimators_h_text() noexcept;
std::string_view estimators_c_text() noexcept;
/// The decotune_estimators.c an export writes: estimators_c_text(), after a comment and
/// `#define DECO_FAST_POW 1` when `fast_pow` (so the powers go to deco_fast_powf whatever the
/// build's flags, unless the build maps DECO_POWF to a function of its own).
std::string exported_estimators_c_text(bool fast_pow);

// ---------------------------------------------------------------------------------------------
// The export

/// The provenance `decotune export` records for `preset`, named `preset_source` (what --preset
/// said, or the file the workbench loaded): decotune's version, the preset's name, description,
/// content hash and scenario, and the error-severity rules its set fails.
ExportProvenance export_provenance(const presets::Preset& preset, std::string preset_source);

/// Whether an export with this provenance is refused: the set fails an error-severity rule and
/// the export is not forced (`--force`, the dialog's Force).
[[nodiscard]] bool export_refused(const ExportProvenance& provenance, bool force) noexcept;

/// Why `target` cannot be the file an export in `format` writes ("expected a file name, got
/// the folder 'fw'"; for c-header, a name other than the two files written beside it; for a
/// folder format, "expected a folder, got the file ..."); empty when it can be.
std::string export_target_problem(ExportFormat format, const std::filesystem::path& target);

/// One file an export writes.
struct ExportFile {
  std::filesystem::path path;
  std::string text;
};

/// Writes `files` all or none: each whole to its temporary file first, then put in place in order
/// (presets::commit_all); throws, with none of the files this call created left, when one cannot
/// be written.
void write_all_or_none(const std::vector<ExportFile>& files);

/// What an export of `set` in `format` to `target` writes, in the order it writes them: for
/// c-header decotune_estimators.h and decotune_estimators.c beside `target`, then the parameter
/// header; for px4-module and ardupilot-library the files in the folder `target` (the
/// estimators first, the file that names the parameters last); otherwise `target` alone. For a
/// file format the last file is always `target`. Writes nothing; throws std::invalid_argument
/// for a set the format cannot carry (a constant beyond float's range) or options it refuses
/// (a vehicle id but for px4-params, fast_pow for a format without C code).
std::vector<ExportFile> export_files(const EstimatorSet& set, const ExportProvenance& provenance,
                                     ExportFormat format, const std::filesystem::path& target,
                                     const ExportOptions& options = {});

/// An export refused because the set fails error-severity rules (export_refused).
class ExportRefused : public std::runtime_error {
 public:
  explicit ExportRefused(std::vector<std::string> failed_rules);
  [[nodiscard]] const std::vector<std::string>& failed_rules() const noexcept {
    return failed_rules_;
  }

 private:
  std::vector<std::string> failed_rules_;
};

/// Exports `set` as `decotune export` does and returns the paths written, in order. All or
/// nothing: the folder of `target` is created if need be (and removed again on failure), every
/// file goes to a temporary file first and is renamed into place, and a file this export
/// created is removed when a later one cannot be committed. Throws std::invalid_argument for a
/// target export_target_problem refuses or a set export_files refuses, ExportRefused when
/// export_refused(provenance, force), and std::runtime_error naming the path when a file or
/// the folder cannot be written; nothing is left behind then.
std::vector<std::filesystem::path> export_set(const EstimatorSet& set,
                                              const ExportProvenance& provenance,
                                              ExportFormat format,
                                              const std::filesystem::path& target, bool force,
                                              const ExportOptions& options = {});

}  // namespace decotune::cli
