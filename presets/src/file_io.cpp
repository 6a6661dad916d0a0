// Reading preset files and writing them atomically.
#include <cerrno>
#include <fstream>
#include <system_error>

#include "decotune/presets/atomic_file.hpp"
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

void write_file_atomic(const fs::path& path, std::string_view text) {
  AtomicFile file(path);
  file.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  file.commit();
}

}  // namespace decotune::presets
