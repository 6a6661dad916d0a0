#pragma once
// An output file that appears complete or not at all: written to a temporary file created
// exclusively in the same folder, flushed to disk and renamed over the target by commit().
// Without commit() (an error, an exception) the temporary file is removed.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <span>
#include <streambuf>

namespace decotune::presets {

class AtomicFile {
 public:
  /// Creates the temporary file; throws std::runtime_error "cannot write '<path>': <why>"
  /// when it cannot.
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Where the contents go. Write errors are detected by commit().
  std::ostream& stream() noexcept { return stream_; }

  /// Flushes, syncs to disk and renames onto the target; throws std::runtime_error naming the
  /// path (and removes the temporary file) when any of it fails. Call at most once.
  void commit();

  /// The target.
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  // Unbuffered adaptor from std::ostream to the C stream, which does the buffering.
  class FileBuf : public std::streambuf {
   public:
    explicit FileBuf(std::FILE* f) noexcept : file_(f) {}
    /// errno of the first write that failed, 0 if none: by commit() errno says nothing of it
    /// any more (a full disk would read as an "Input/output error").
    [[nodiscard]] int first_error() const noexcept { return first_error_; }

   protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* s, std::streamsize n) override;

   private:
    void note_error() noexcept;

    std::FILE* file_;
    int first_error_{0};
  };

  void discard() noexcept;

  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::FILE* file_{nullptr};
  std::unique_ptr<FileBuf> buf_;
  std::ostream stream_{nullptr};
};

/// Commits the files of one output in order, all or none: a full disk shows only when a file is
/// committed, and when one cannot be, the targets this call created are removed again, those it
/// replaced get their old contents back (kept under a hidden hard link until the end), and the
/// rest are left uncommitted (their temporary files go with them), so a folder holds the whole
/// new output or what it held before. The error is rethrown. Put the largest file first: it is
/// the one a full disk stops.
void commit_all(std::span<AtomicFile* const> files);

}  // namespace decotune::presets
