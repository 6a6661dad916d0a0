// The Arduino example sketch on the paper's flight computer (docs/firmware.md section 5): the real
// firmware/examples/arduino/decotune_example.ino built for the Arduino Mega 2560 with Debian's
// Arduino AVR core and avr-gcc, as the Arduino IDE builds it, and run under simavr at 16 MHz with
// the core's own micros() (Timer0), so a loop pass takes the simulated time it takes on the board.
// With a scheme that fits the period the sketch steps at every sample time; with one that does
// not, it reports every overrun, skips the missed sample times and steps with the real elapsed
// time, so the time the estimators are stepped through is the time that passed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::have_tool;
using test_support::read_all;
using test_support::run_cli;
using test_support::run_in;
using test_support::simavr_console_lines;
using test_support::TempDir;

/// Where the Debian package arduino-core-avr installs the AVR core (`dpkg -L arduino-core-avr`).
const fs::path kAvrPlatform = "/usr/share/arduino/hardware/arduino/avr";
constexpr int kStopAfterS = 5;     // DECO_EXAMPLE_STOP_AFTER_S: simulated seconds of a run
constexpr long kPeriodUs = 10000;  // the paper preset's Ts, 10 ms

/// The Arduino IDE's compile flags for the Mega 2560 (the AVR core's platform.txt and boards.txt:
/// compiler.c.flags, compiler.cpp.flags, mega.build.*), without -flto and the dependency files.
std::string mega_flags() {
  return "-mmcu=atmega2560 -DF_CPU=16000000L -DARDUINO=10807 -DARDUINO_AVR_MEGA2560 "
         "-DARDUINO_ARCH_AVR -Os -g -ffunction-sections -fdata-sections -I'" +
         (kAvrPlatform / "cores" / "arduino").string() + "' -I'" +
         (kAvrPlatform / "variants" / "mega").string() + "'";
}
const char* const kCxxFlags =
    " -std=gnu++11 -fpermissive -fno-exceptions -fno-threadsafe-statics -Wno-error=narrowing";

/// Builds the whole core into `dir`/core.a, as the IDE does (compiled with -w, its default
/// warning level). WString.cpp reads DECIMAL_DIG from <float.h>, which avr-gcc 5.4 defines for C99
/// only, not for C++11; it is given as the compiler's own __DECIMAL_DIG__.
std::string core_commands() {
  std::vector<fs::path> sources;
  for (const auto& entry : fs::directory_iterator(kAvrPlatform / "cores" / "arduino")) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".c" || ext == ".cpp" || ext == ".S") sources.push_back(entry.path());
  }
  std::sort(sources.begin(), sources.end());
  std::string commands = "mkdir -p core";
  for (const fs::path& source : sources) {
    const std::string ext = source.extension().string();
    const std::string compiler =
        ext == ".cpp" ? std::string("avr-g++") + kCxxFlags + " -DDECIMAL_DIG=__DECIMAL_DIG__"
        : ext == ".c" ? std::string("avr-gcc -std=gnu11")
                      : std::string("avr-gcc -x assembler-with-cpp");
    commands += " && " + compiler + " " + mega_flags() + " -w -c '" + source.string() +
                "' -o core/" + source.filename().string() + ".o";
  }
  return commands + " && avr-ar rcs core.a core/*.o";
}

struct Overrun {
  unsigned long count, pass_us, period_us, skipped;
};

struct Estimate {
  double t, x1, x2, x4;
};

struct SketchRun {
  std::vector<Overrun> overruns;
  std::vector<Estimate> estimates;  // the twice-a-second lines
  bool summary = false;
  unsigned long steps = 0, sample_times = 0, overrun_count = 0, stepped_us = 0, elapsed_us = 0,
                longest_pass_us = 0;
  bool fault = false;
};

SketchRun parse(const std::vector<std::string>& lines) {
  SketchRun sketch;
  for (const std::string& line : lines) {
    Overrun o{};
    Estimate e{};
    if (std::sscanf(line.c_str(),
                    "overrun %lu: pass %lu us, period %lu us, %lu sample time(s) skipped", &o.count,
                    &o.pass_us, &o.period_us, &o.skipped) == 4) {
      sketch.overruns.push_back(o);
    } else if (std::sscanf(line.c_str(),
                           "summary steps %lu sample_times %lu overruns %lu stepped_us %lu "
                           "elapsed_us %lu longest_pass_us %lu",
                           &sketch.steps, &sketch.sample_times, &sketch.overrun_count,
                           &sketch.stepped_us, &sketch.elapsed_us, &sketch.longest_pass_us) == 6) {
      sketch.summary = true;
    } else if (std::sscanf(line.c_str(), "%lf %lf %lf %lf", &e.t, &e.x1, &e.x2, &e.x4) == 4) {
      sketch.estimates.push_back(e);
    } else if (line.find("fault") != std::string::npos) {
      sketch.fault = true;
    }
  }
  return sketch;
}

/// Exports `preset` beside the sketch, builds the sketch with the core for the Mega 2560 and runs
/// it under simavr for kStopAfterS simulated seconds. The sketch becomes a .cpp with Arduino.h
/// included first, as the IDE makes it (the sketch declares its functions before their use, so
/// the IDE's generated prototypes are not needed).
SketchRun build_and_run(const TempDir& dir, const std::string& preset) {
  const fs::path sketch = dir.path() / "decotune_example";
  const auto r = run_cli({"export", "--preset", preset, "--format", "c-header", "--out",
                          (sketch / "decotune_params.h").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  if (r.code != 0) return {};
  const fs::path ino =
      fs::path(DECOTUNE_SOURCE_DIR) / "firmware" / "examples" / "arduino" / "decotune_example.ino";
  dir.write("decotune_example/decotune_example.ino.cpp",
            "#include <Arduino.h>\n#line 1 \"" + ino.string() + "\"\n" + read_all(ino));
  const std::string warnings = " -Wall -Wextra -Werror";
  const std::string build =
      core_commands() + " && avr-gcc -std=gnu11 " + mega_flags() + warnings +
      " -c decotune_example/decotune_estimators.c -o estimators.o && avr-g++" + kCxxFlags + " " +
      mega_flags() + warnings + " -DDECO_EXAMPLE_STOP_AFTER_S=" + std::to_string(kStopAfterS) +
      " -c decotune_example/decotune_example.ino.cpp -o sketch.o && avr-gcc -mmcu=atmega2560 -Os "
      "-Wl,--gc-sections sketch.o estimators.o core.a -lm -o sketch.elf && avr-size sketch.elf";
  if (!run_in(dir.path(), build)) return {};
  std::printf("[ avr-size ]\n%s", read_all(dir.path() / "log.txt").c_str());
  // simavr prints the UART on stderr and never exits by itself if the program spins, hence the
  // timeout; the sketch's summary ends in cli(); sleep_cpu(), which simavr takes as the end.
  if (!run_in(dir.path(),
              "timeout 60 simavr -m atmega2560 -f 16000000 sketch.elf > simavr.txt 2>&1")) {
    return {};
  }
  return parse(simavr_console_lines(read_all(dir.path() / "simavr.txt")));
}

bool have_tools() {
  return have_tool("avr-gcc") && have_tool("avr-g++") && have_tool("avr-ar") &&
         have_tool("avr-size") && have_tool("simavr") &&
         fs::exists(kAvrPlatform / "cores" / "arduino" / "Arduino.h") &&
         fs::exists(kAvrPlatform / "variants" / "mega" / "pins_arduino.h");
}
constexpr const char* kMissing =
    "avr-gcc, simavr or the Arduino AVR core not found (scripts/setup.sh installs gcc-avr avr-libc "
    "simavr arduino-core-avr)";

TEST(FirmwareArduino, ForwardEulerAt100HzStepsAtEverySampleTimeWithoutAnOverrun) {
  if (!have_tools()) GTEST_SKIP() << kMissing;
  TempDir dir;
  // The paper preset with forward Euler, which fits 10 ms for three channels (docs/firmware.md 6).
  std::string preset = read_all(fs::path(DECOTUNE_SOURCE_DIR) / "presets" / "paper.yaml");
  const std::string from = "discretisation: semi-implicit";
  ASSERT_NE(preset.find(from), std::string::npos);
  preset.replace(preset.find(from), from.size(), "discretisation: forward-euler");
  const SketchRun sketch = build_and_run(dir, dir.write("forward-euler.yaml", preset).string());
  ASSERT_TRUE(sketch.summary) << read_all(dir.path() / "simavr.txt").substr(0, 3000);
  std::printf(
      "[ forward-euler, Ts = 10 ms ] %d s simulated: %lu steps, %lu sample times, %lu overruns "
      "(%zu reported); stepped through %lu us in %lu us from the first step to the last; longest "
      "pass %lu us\n",
      kStopAfterS, sketch.steps, sketch.sample_times, sketch.overrun_count, sketch.overruns.size(),
      sketch.stepped_us, sketch.elapsed_us, sketch.longest_pass_us);
  const long expected_steps = kStopAfterS * 1000000L / kPeriodUs;
  EXPECT_LE(std::labs(static_cast<long>(sketch.steps) - expected_steps), 1L);
  EXPECT_EQ(sketch.sample_times, sketch.steps);
  EXPECT_EQ(sketch.overrun_count, 0u);
  EXPECT_TRUE(sketch.overruns.empty());
  EXPECT_FALSE(sketch.fault);
  EXPECT_LT(sketch.longest_pass_us, static_cast<unsigned long>(kPeriodUs));
  EXPECT_LE(std::labs(static_cast<long>(sketch.stepped_us) - static_cast<long>(sketch.elapsed_us)),
            kPeriodUs);
  EXPECT_EQ(sketch.estimates.size(), static_cast<std::size_t>(2 * kStopAfterS));
}

TEST(FirmwareArduino, SemiImplicitAt100HzReportsOverrunsAndStepsThroughTheElapsedTime) {
  if (!have_tools()) GTEST_SKIP() << kMissing;
  TempDir dir;
  // The paper preset as it is: the semi-implicit scheme, whose three-channel pass takes longer
  // than Ts = 10 ms on the ATmega2560 (docs/firmware.md 6).
  const SketchRun sketch = build_and_run(dir, "paper");
  ASSERT_TRUE(sketch.summary) << read_all(dir.path() / "simavr.txt").substr(0, 3000);
  ASSERT_FALSE(sketch.overruns.empty());
  unsigned long skipped = 0, shortest = ~0ul, longest = 0;
  for (std::size_t i = 0; i < sketch.overruns.size(); ++i) {
    const Overrun& o = sketch.overruns[i];
    EXPECT_EQ(o.count, i + 1) << "the running count";
    EXPECT_EQ(o.period_us, static_cast<unsigned long>(kPeriodUs));
    EXPECT_GT(o.pass_us, o.period_us) << "overrun " << o.count;
    // The pass ran past the next sample time and the sample times up to its end are skipped: as
    // many as whole periods in the pass, one more when the pass started late enough.
    EXPECT_GE(o.skipped, o.pass_us / o.period_us) << "overrun " << o.count;
    EXPECT_LE(o.skipped, o.pass_us / o.period_us + 1) << "overrun " << o.count;
    skipped += o.skipped;
    shortest = std::min(shortest, o.pass_us);
    longest = std::max(longest, o.pass_us);
  }
  const long expected_sample_times = kStopAfterS * 1000000L / kPeriodUs;
  std::printf(
      "[ semi-implicit, Ts = 10 ms ] %d s simulated: %lu steps, %lu sample times, %lu overruns "
      "(%zu reported, passes of %lu to %lu us), %lu sample times skipped; stepped through %lu us "
      "in %lu us from the first step to the last (a loop stepping dt = Ts would have stepped "
      "through %lu us); longest pass %lu us\n",
      kStopAfterS, sketch.steps, sketch.sample_times, sketch.overrun_count, sketch.overruns.size(),
      shortest, longest, skipped, sketch.stepped_us, sketch.elapsed_us,
      (sketch.steps - 1) * static_cast<unsigned long>(kPeriodUs), sketch.longest_pass_us);
  for (std::size_t i = 0; i < std::min<std::size_t>(3, sketch.overruns.size()); ++i) {
    const Overrun& o = sketch.overruns[i];
    std::printf("  overrun %lu: pass %lu us, %lu sample time(s) skipped\n", o.count, o.pass_us,
                o.skipped);
  }
  std::map<unsigned long, int> by_skipped;  // how many overruns skipped 1, 2, ... sample times
  for (const Overrun& o : sketch.overruns) ++by_skipped[o.skipped];
  for (const auto& [k, n] : by_skipped)
    std::printf("  %d overruns skipped %lu sample time(s)\n", n, k);
  EXPECT_EQ(sketch.overrun_count, sketch.overruns.size());
  EXPECT_EQ(sketch.longest_pass_us, longest);
  // Every sample time was either stepped at or skipped and stepped through by the next step.
  EXPECT_EQ(sketch.steps + skipped, sketch.sample_times);
  EXPECT_GE(static_cast<long>(sketch.sample_times), expected_sample_times);
  EXPECT_LT(static_cast<long>(sketch.steps), expected_sample_times);
  // Nothing silently lost: the dt of the steps add up to the simulated time that passed.
  EXPECT_LE(std::labs(static_cast<long>(sketch.stepped_us) - static_cast<long>(sketch.elapsed_us)),
            kPeriodUs);
  EXPECT_FALSE(sketch.fault);
  // And the estimates still follow the vehicle (x = 2 sin t, x' = 2 cos t, no uncertainty): had
  // the steps covered only Ts each, xh2 would have to be a multiple of the true velocity for xh1
  // to keep up with the position readings.
  ASSERT_GE(sketch.estimates.size(), static_cast<std::size_t>(2 * kStopAfterS - 1));
  for (const Estimate& e : sketch.estimates) {
    if (e.t < 1.5) continue;  // the start from zero
    EXPECT_NEAR(e.x1, 2.0 * std::sin(e.t), 0.1) << "t = " << e.t;
    EXPECT_NEAR(e.x2, 2.0 * std::cos(e.t), 0.1) << "t = " << e.t;
    EXPECT_NEAR(e.x4, 0.0, 0.1) << "t = " << e.t;
  }
}

}  // namespace
}  // namespace decotune::cli
