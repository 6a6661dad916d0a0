// decotune export: a preset's estimators as a C header (with the reference C implementation
// beside it), JSON, a PX4 .params file or an ArduPilot .param file (docs/firmware.md).
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/presets/atomic_file.hpp"
#include "decotune/presets/presets.hpp"
#include "export.hpp"
#include "out_folder.hpp"

#ifndef DECOTUNE_VERSION
#define DECOTUNE_VERSION "0.0.0"
#endif

namespace decotune::cli {

namespace fs = std::filesystem;

namespace {}  // namespace

int run_export(const ExportArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<ExportFormat> format = parse_export_format(args.format);
  if (!format) {
    throw UsageError("--format: expected c-header, json, px4-params or ardupilot-param, got '" +
                     args.format + "'");
  }
  if (args.out.empty()) throw UsageError("--out: expected a file name, got ''");
  const fs::path target(args.out);
  std::error_code ec;
  if (!target.has_filename() || fs::is_directory(target, ec)) {
    throw UsageError("--out: expected a file name, got the folder '" + args.out + "'");
  }
  const fs::path parent = target.parent_path();
  const fs::path impl_h = parent / "decotune_estimators.h";
  const fs::path impl_c = parent / "decotune_estimators.c";
  if (*format == ExportFormat::kCHeader &&
      (target.filename() == impl_h.filename() || target.filename() == impl_c.filename())) {
    throw UsageError("--out: expected a name other than " + target.filename().string() +
                     ", which the export writes beside the parameter header");
  }

  const presets::Preset preset = presets::load_preset(args.preset);
  ExportProvenance provenance{DECOTUNE_VERSION,
                              preset.name,
                              args.preset,
                              preset.description,
                              fnv1a64_hex(presets::to_yaml(preset)),
                              presets::scenario_name(preset.scenario),
                              failed_error_rules(preset)};
  if (!provenance.failed_rules.empty()) {
    if (!args.force) {
      err << "decotune: " << args.preset
          << ": refusing to export a set that fails error-severity rules (--force exports it "
             "anyway and records them):\n";
      for (const std::string& r : provenance.failed_rules) err << "  " << r << '\n';
      return kExitNegative;
    }
    err << "decotune: warning: exporting with --force a set that fails "
        << provenance.failed_rules.size() << " error-severity rule(s)\n";
  }

  std::vector<std::pair<fs::path, std::string>> files;
  switch (*format) {
    case ExportFormat::kCHeader:
      files.emplace_back(impl_h, std::string(estimators_h_text()));
      files.emplace_back(impl_c, std::string(estimators_c_text()));
      files.emplace_back(target, c_header_text(preset.estimators, provenance));
      break;
    case ExportFormat::kJson:
      files.emplace_back(target, json_text(preset.estimators, provenance));
      break;
    case ExportFormat::kPx4Params:
      files.emplace_back(target, px4_params_text(preset.estimators, provenance));
      break;
    case ExportFormat::kArduPilotParam:
      files.emplace_back(target, ardupilot_param_text(preset.estimators, provenance));
      break;
  }

  // All or nothing: the folder (if this run creates it) goes again on failure, every file is
  // written to a temporary file first, and a file this run created is removed when a later one
  // cannot be committed.
  OutFolder folder(parent.empty() ? std::string(".") : parent.string());
  std::vector<std::unique_ptr<presets::AtomicFile>> pending;
  for (const auto& [path, content] : files) {
    pending.push_back(std::make_unique<presets::AtomicFile>(path));
    pending.back()->stream() << content;
  }
  std::vector<fs::path> created;
  try {
    for (std::size_t i = 0; i < files.size(); ++i) {
      const bool existed = fs::exists(files[i].first, ec);
      pending[i]->commit();
      if (!existed) created.push_back(files[i].first);
    }
  } catch (...) {
    for (const fs::path& p : created) fs::remove(p, ec);
    throw;
  }
  folder.keep();
  for (const auto& f : files) out << "wrote " << f.first.string() << '\n';
  return kExitOk;
}

}  // namespace decotune::cli
