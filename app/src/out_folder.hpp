#pragma once
// An output folder (`--out DIR`) that is complete or absent: the folders a run creates are
// removed again unless the run keeps them, so a failure leaves nothing half-written. Each file in
// it is written atomically (presets::AtomicFile / write_file_atomic).

#include <filesystem>
#include <string>
#include <system_error>

#include "commands.hpp"

namespace decotune::cli {

/// The folder --out names, created if need be. A folder this run creates is removed again if the
/// run fails before keep() (nothing half-written is left behind).
class OutFolder {
 public:
  explicit OutFolder(const std::string& out_dir) : dir_(out_dir) {
    std::error_code ec;
    // The outermost folder this run creates, so a failure can remove all it made.
    for (std::filesystem::path p = std::filesystem::absolute(dir_, ec);
         !p.empty() && !std::filesystem::exists(p, ec); p = p.parent_path()) {
      created_ = p;
      if (p == p.parent_path()) break;
    }
    std::filesystem::create_directories(dir_, ec);
    if (ec || !std::filesystem::is_directory(dir_)) {
      throw UsageError(out_dir + ": --out: expected a folder that can be created or written" +
                       (ec ? ": " + ec.message() : std::string()));
    }
  }
  OutFolder(const OutFolder&) = delete;
  OutFolder& operator=(const OutFolder&) = delete;
  ~OutFolder() {
    std::error_code ignored;
    if (!keep_ && !created_.empty()) std::filesystem::remove_all(created_, ignored);
  }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return dir_; }
  void keep() noexcept { keep_ = true; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path created_;
  bool keep_ = false;
};

}  // namespace decotune::cli
