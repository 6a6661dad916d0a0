// Reading preset files and writing them atomically.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>

#if __has_include(<unistd.h>)
#include <unistd.h>
#define DECOTUNE_HAVE_FSYNC 1
#endif

#include "decotune/presets/presets.hpp"
#include "text_file.hpp"

namespace decotune::presets {
namespace fs = std::filesystem;

namespace detail {

TextFile read_text_file(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) {
    const std::error_code why =
        ec ? ec : std::make_error_code(std::errc::no_such_file_or_directory);
    return {std::nullopt, "a file that cannot be opened (" + why.message() + ")"};
  }
  if (fs::is_directory(status)) return {std::nullopt, "a directory"};

  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno != 0 ? errno : EACCES;
    return {std::nullopt, "a file that cannot be opened (" +
                              std::error_code(err, std::generic_category()).message() + ")"};
  }
  // Read in chunks rather than trusting the reported size: the path may be a pipe or a device.
  std::string text;
  char chunk[1 << 16];
  while (in) {
    in.read(chunk, sizeof chunk);
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      return {std::nullopt, "a file larger than " + std::to_string(kMaxFileBytes >> 20) + " MiB"};
    }
  }
  if (in.bad()) return {std::nullopt, "a file that cannot be read (input/output error)"};
  return {std::move(text), {}};
}

}  // namespace detail

namespace {

[[noreturn]] void throw_write_error(const fs::path& path, const std::error_code& why) {
  throw std::runtime_error("cannot write '" + path.string() + "': " + why.message());
}

std::error_code errno_code(int fallback) {
  return {errno != 0 ? errno : fallback, std::generic_category()};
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

void write_file_atomic(const fs::path& path, std::string_view text) {
  if (path.filename().empty()) {
    throw_write_error(path, std::make_error_code(std::errc::is_a_directory));
  }
  fs::path temp;
  std::FILE* file = nullptr;
  for (int attempt = 0; attempt < 16 && file == nullptr; ++attempt) {
    temp = temporary_name(path);
    errno = 0;
    file = std::fopen(temp.string().c_str(), "wbx");  // "x": fail if it exists, never clobber
    if (file == nullptr && errno != EEXIST) throw_write_error(path, errno_code(EIO));
  }
  if (file == nullptr) throw_write_error(path, std::make_error_code(std::errc::file_exists));

  // From here on every failure removes the temporary file before throwing.
  auto fail = [&](const std::error_code& why) {
    if (file != nullptr) std::fclose(file);
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw_write_error(path, why);
  };
  errno = 0;
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    fail(errno_code(EIO));
  }
  if (std::fflush(file) != 0) fail(errno_code(EIO));
#ifdef DECOTUNE_HAVE_FSYNC
  // The data must be on disk before the rename makes it visible under the real name.
  if (::fsync(::fileno(file)) != 0) fail(errno_code(EIO));
#endif
  const int closed = std::fclose(file);
  file = nullptr;
  if (closed != 0) fail(errno_code(EIO));

  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) fail(ec);
}

}  // namespace decotune::presets
