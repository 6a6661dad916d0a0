#pragma once
// An output file that appears complete or not at all: written to a temporary file in the same
// folder and renamed over the target by commit(). Without commit() (an error, an exception)
// the temporary file is removed.

#include <filesystem>
#include <fstream>

namespace decotune::presets {

class AtomicFile {
 public:
  /// Opens the temporary file; throws std::runtime_error naming `path` when it cannot.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream() noexcept { return out_; }
  /// Flushes, checks that every write succeeded and renames onto the target; throws
  /// std::runtime_error naming the path otherwise (and removes the temporary file).
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_{false};
};

}  // namespace decotune::presets
