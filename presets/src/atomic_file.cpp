#include "decotune/presets/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace decotune::presets {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void throw_write_error(const fs::path& path, const std::error_code& why) {
  throw std::runtime_error("cannot write '" + path.string() + "': " + why.message());
}

std::error_code errno_code(int err, int fallback = EIO) {
  return {err != 0 ? err : fallback, std::generic_category()};
}

// A name for the temporary file beside `path` that no concurrent writer picks: the target's
// name, hidden, with 64 random bits.
fs::path temporary_name(const fs::path& path) {
  static thread_local std::mt19937_64 rng{[] {
    std::random_device device;
    return (std::uint64_t{device()} << 32) ^ device();
  }()};
  char suffix[24];
  std::snprintf(suffix, sizeof suffix, ".tmp-%016llx", static_cast<unsigned long long>(rng()));
  std::string name(1, '.');
  name.append(path.filename().string()).append(suffix);
  return path.parent_path() / name;
}

}  // namespace

void AtomicFile::FileBuf::note_error() noexcept {
  if (first_error_ == 0) first_error_ = errno != 0 ? errno : EIO;
}

AtomicFile::FileBuf::int_type AtomicFile::FileBuf::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
  errno = 0;
  if (std::fputc(traits_type::to_char_type(c), file_) == EOF) {
    note_error();
    return traits_type::eof();
  }
  return c;
}

std::streamsize AtomicFile::FileBuf::xsputn(const char* s, std::streamsize n) {
  errno = 0;
  const std::size_t written = std::fwrite(s, 1, static_cast<std::size_t>(n), file_);
  if (written < static_cast<std::size_t>(n)) note_error();
  return static_cast<std::streamsize>(written);
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  if (path_.filename().empty()) {
    throw_write_error(path_, std::make_error_code(std::errc::is_a_directory));
  }
  for (int attempt = 0; attempt < 16 && file_ == nullptr; ++attempt) {
    temp_ = temporary_name(path_);
    errno = 0;
    file_ = std::fopen(temp_.string().c_str(), "wbx");  // "x": fail if it exists, never clobber
    if (file_ == nullptr && errno != EEXIST) throw_write_error(path_, errno_code(errno));
  }
  if (file_ == nullptr) throw_write_error(path_, std::make_error_code(std::errc::file_exists));
  buf_ = std::make_unique<FileBuf>(file_);
  stream_.rdbuf(buf_.get());
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() noexcept {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  if (!temp_.empty()) {
    std::error_code ignored;
    fs::remove(temp_, ignored);
    temp_.clear();
  }
}

void AtomicFile::commit() {
  if (file_ == nullptr)
    throw_write_error(path_, std::make_error_code(std::errc::bad_file_descriptor));
  auto fail = [&](const std::error_code& why) {
    discard();
    throw_write_error(path_, why);
  };
  errno = 0;
  stream_.flush();
  // The first failed write's reason (EFBIG, ENOSPC), which later calls no longer carry.
  if (buf_->first_error() != 0) fail(errno_code(buf_->first_error()));
  if (!stream_ || std::ferror(file_)) fail(errno_code(errno));
  if (std::fflush(file_) != 0) fail(errno_code(errno));
  // The data must be on disk before the rename makes it visible under the real name.
  if (::fsync(::fileno(file_)) != 0) fail(errno_code(errno));
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) fail(errno_code(errno));
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) fail(ec);
  temp_.clear();
}

void commit_all(std::span<AtomicFile* const> files) {
  // Each target's old contents are kept under a hidden name (a hard link: no copy, and a rename
  // puts it back atomically) until every file is in place.
  struct Placed {
    fs::path target;
    fs::path old;  ///< the old contents; empty when the target did not exist or cannot be kept
    bool existed;
  };
  std::vector<Placed> placed;
  std::error_code ignored;
  try {
    for (AtomicFile* file : files) {
      Placed p{file->path(), {}, fs::exists(file->path(), ignored)};
      if (p.existed) {
        std::error_code ec;
        p.old = temporary_name(p.target);
        fs::create_hard_link(p.target, p.old, ec);
        if (ec) p.old.clear();
      }
      placed.push_back(p);
      file->commit();
    }
  } catch (...) {
    for (const Placed& p : placed) {
      if (!p.old.empty()) {
        fs::rename(p.old, p.target, ignored);
      } else if (!p.existed) {
        fs::remove(p.target, ignored);
      }
    }
    throw;
  }
  for (const Placed& p : placed) {
    if (!p.old.empty()) fs::remove(p.old, ignored);
  }
}

}  // namespace decotune::presets
