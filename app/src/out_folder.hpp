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
/// run fails before keep() (nothing half-written is left behind): with everything in it, or,
/// for a folder other runs may write into at the same time (batch shards), only while empty.
class OutFolder {
 public:
  enum class OnFailure { kRemoveAll, kRemoveIfEmpty };

  explicit OutFolder(const std::string& out_dir, OnFailure on_failure = OnFailure::kRemoveAll)
      : dir_(out_dir), on_failure_(on_failure) {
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
    if (keep_ || created_.empty()) return;
    std::error_code ec;
    if (on_failure_ == OnFailure::kRemoveAll) {
      std::filesystem::remove_all(created_, ec);
      return;
    }
    // Innermost first; a folder that is not empty (another run's files) stops the walk.
    for (std::filesystem::path p = std::filesystem::absolute(dir_, ec); !ec && !p.empty();
         p = p.parent_path()) {
      if (!std::filesystem::remove(p, ec) || p == created_) break;
    }
  }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return dir_; }
  void keep() noexcept { keep_ = true; }

 private:
  std::filesystem::path dir_;
  std::filesystem::path created_;
  OnFailure on_failure_;
  bool keep_ = false;
};

}  // namespace decotune::cli
