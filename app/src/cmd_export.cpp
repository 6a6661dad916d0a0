// decotune export: a preset's estimators as a C header (with the reference C implementation
// beside it), JSON, a PX4 .params file, an ArduPilot .param file, a PX4 module or an ArduPilot
// library declaring the parameters (docs/firmware.md). The
// export itself is export_set (export.hpp), which the workbench's export dialog runs too.
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/presets/presets.hpp"
#include "export.hpp"

namespace decotune::cli {

namespace fs = std::filesystem;

int run_export(const ExportArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<ExportFormat> format = parse_export_format(args.format);
  if (!format) {
    throw UsageError(
        "--format: expected c-header, json, px4-params, ardupilot-param, px4-module or "
        "ardupilot-library, got '" +
        args.format + "'");
  }
  ExportOptions options;
  if (args.vehicle_id) {
    const std::string& v = *args.vehicle_id;
    if (*format != ExportFormat::kPx4Params) {
      throw UsageError("--vehicle-id: expected no --vehicle-id with --format " + args.format +
                       " (only a px4-params file names the vehicle), got '" + v + "'");
    }
    int id = 0;
    const bool digits =
        !v.empty() && v.size() <= 3 && v.find_first_not_of("0123456789") == std::string::npos;
    if (digits) id = std::stoi(v);
    if (!digits || id < kMinVehicleId || id > kMaxVehicleId) {
      throw UsageError("--vehicle-id: expected a MAVLink system id, an integer in [1, 255], got '" +
                       v + "'");
    }
    options.vehicle_id = id;
  }
  if (args.fast_pow) {
    if (!writes_c_code(*format)) {
      throw UsageError("--fast-pow: expected no --fast-pow with --format " + args.format +
                       " (it writes no C code; c-header, px4-module and ardupilot-library do)");
    }
    options.fast_pow = true;
  }
  const fs::path target(args.out);
  if (const std::string problem = export_target_problem(*format, target); !problem.empty()) {
    throw UsageError("--out: " + problem);
  }

  const presets::Preset preset = presets::load_preset(args.preset);
  const ExportProvenance provenance = export_provenance(preset, args.preset);
  if (export_refused(provenance, args.force)) {
    err << "decotune: " << args.preset
        << ": refusing to export a set that fails error-severity rules (--force exports it "
           "anyway and records them):\n";
    for (const std::string& r : provenance.failed_rules) err << "  " << r << '\n';
    return kExitNegative;
  }
  if (!provenance.failed_rules.empty()) {
    err << "decotune: warning: exporting with --force a set that fails "
        << provenance.failed_rules.size() << " error-severity rule(s)\n";
  }
  for (const fs::path& p :
       export_set(preset.estimators, provenance, *format, target, args.force, options)) {
    out << "wrote " << p.string() << '\n';
  }
  return kExitOk;
}

}  // namespace decotune::cli
