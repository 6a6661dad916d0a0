#include "decotune/engine/number_format.hpp"

#include <locale.h>  // newlocale, uselocale (POSIX)

#include <charconv>
#include <clocale>
#include <cstdarg>
#include <cstdio>

namespace decotune {

std::string format_g(double v, int precision) {
  char buffer[64];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, precision);
  if (result.ec != std::errc()) {
    // Unreachable for precision <= 40 (at most 17 significant digits are ever printed, the
    // rest is padding that %g drops); a precision beyond it falls back to 17 digits.
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 17);
    return std::string(buffer, r.ptr);
  }
  return std::string(buffer, result.ptr);
}

namespace {
/// The "C" locale, made once (newlocale of "C" cannot fail for want of locale files).
locale_t c_locale() {
  static const locale_t c = newlocale(LC_ALL_MASK, "C", static_cast<locale_t>(nullptr));
  return c;
}
}  // namespace

int c_snprintf(char* buffer, std::size_t size, const char* format, ...) {
  const locale_t c = c_locale();
  const locale_t previous = c != static_cast<locale_t>(nullptr) ? uselocale(c) : nullptr;
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, size, format, args);
  va_end(args);
  if (previous != static_cast<locale_t>(nullptr)) uselocale(previous);
  return n;
}

}  // namespace decotune
