// libFuzzer target: the preset and scenario loader on arbitrary bytes.
//
// Findings: any exception but presets::PresetError (the loader's one way of refusing input), a
// crash or sanitizer report, and a broken round trip: a preset or scenario that parses must be
// written by to_yaml() as YAML that parses back to an equal value.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include "decotune/presets/presets.hpp"

namespace {

namespace presets = decotune::presets;

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_presets: %s\n%s\n", what, detail.c_str());
  std::abort();
}

template <class Parse>
void check_round_trip(std::string_view text, Parse parse) {
  try {
    const auto first = parse(text);
    const std::string yaml = presets::to_yaml(first);
    try {
      if (!(parse(yaml) == first)) finding("to_yaml() reads back different", yaml);
    } catch (const presets::PresetError& e) {
      finding("to_yaml() wrote YAML the loader refuses", std::string(e.what()) + "\n" + yaml);
    }
  } catch (const presets::PresetError&) {
    // Refused with a message: what the loader is for.
  } catch (const std::exception& e) {
    finding("an exception other than PresetError", e.what());
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // A relative `scenario.base` is resolved against the input's folder, here the current one:
  // make that an empty scratch folder, so what the fuzzer finds does not depend on where it ran.
  std::error_code ec;
  const auto dir = std::filesystem::temp_directory_path(ec) / "decotune-fuzz-presets";
  std::filesystem::create_directories(dir, ec);
  std::filesystem::current_path(dir, ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_round_trip(text, [](std::string_view t) { return presets::parse_preset(t, "fuzz.yaml"); });
  check_round_trip(text,
                   [](std::string_view t) { return presets::parse_scenario(t, "fuzz.yaml"); });
  return 0;
}
