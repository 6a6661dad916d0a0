#pragma once
// Numbers written the same whatever the process locale: '.' as the decimal point, no digit
// grouping. The workbench (Qt) sets the C library's locale from the environment, and under a
// locale such as de_DE.UTF-8 plain printf("%g") writes "0,01", which a C compiler, a YAML or a
// CSV reader reads as something else. Everything decotune writes to a file or a message goes
// through these instead of the C library's locale-dependent printf family.

#include <cstddef>
#include <string>

namespace decotune {

/// `v` as printf("%.<precision>g") writes it in the "C" locale ("0.00999999978", "1e+09",
/// "inf", "nan"), whatever the process locale (std::to_chars).
std::string format_g(double v, int precision = 6);

/// std::snprintf with the "C" locale's conventions for this call alone (POSIX uselocale on this
/// thread), whatever setlocale() set: the same format string, arguments and return value.
int c_snprintf(char* buffer, std::size_t size, const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

}  // namespace decotune
