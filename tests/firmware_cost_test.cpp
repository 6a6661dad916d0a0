// The cost model of `check --target` (docs/firmware.md section 6): tests/firmware_cost/
// cost_probe.c measures, on each target, powf's and sqrtf's worst time over sweeps of their
// arguments and the time of every step of both estimators outside powf and sqrtf over random and
// adversarial states (the adversarial ones, found on the host, use all or all but one of the
// planned evaluations); this derives each constant of the model from those figures and asserts
// the constants compiled into decotune (analysis::TargetTiming) are at least that, so the
// bound stays a bound when the code changes. Skipped where a target's tools are missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "decotune/analysis/rules.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
namespace an = decotune::analysis;
using test_support::have_tool;
using test_support::read_all;
using test_support::run_cli;
using test_support::run_in;
using test_support::TempDir;

// The margins (docs/firmware.md 6): powf's and sqrtf's worst over the sweep and over every call
// the measured steps made, times 1.1, as the sweep is not every float; the other work's slope per
// evaluation times 1.25 (AVR soft float and the branches of an evaluation vary with the
// operands), the fixed part raised until every measured step lies under the line.
constexpr double kCallMargin = 1.1;
constexpr double kOtherMargin = 1.25;
constexpr int kStates = 100;  // random states per parameter set

struct Cell {
  int evaluations;
  double max_other;
};

struct Measured {
  double pow = 0, sqrtf = 0;
  // [estimator][scheme]: fixed and per evaluation
  an::StepCost cost[2][3];
  int max_evaluations[2] = {0, 0};
  unsigned long steps = 0;
  int mismatches = -1;
  bool done = false;
};

/// The program's records, its times in the target's unit times `scale`.
Measured derive(const std::string& text, double scale) {
  Measured m;
  std::map<std::pair<int, int>, std::vector<Cell>> cells;
  double repeat = 1, powf_sweep = 0, powf_insitu = 0, sqrtf_sweep = 0, sqrtf_insitu = 0;
  std::istringstream in(std::regex_replace(text, std::regex("\x1b\\[[0-9;]*m"), ""));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '.') line.pop_back();  // simavr's newline
    std::istringstream l(line);
    std::string tag, word;
    l >> tag;
    if (tag == "unit") {
      l >> word >> word >> repeat;
    } else if (tag == "powf_sweep") {
      l >> powf_sweep;
    } else if (tag == "powf_insitu") {
      l >> powf_insitu;
    } else if (tag == "sqrtf_sweep") {
      l >> sqrtf_sweep;
    } else if (tag == "sqrtf_insitu") {
      l >> sqrtf_insitu;
    } else if (tag == "agg") {
      int e, s, n;
      unsigned long count;
      double lo, hi, step;
      l >> e >> s >> n >> count >> lo >> hi >> step;
      cells[{e, s}].push_back({n, hi * scale / repeat});
      m.steps += count;
      m.max_evaluations[e] = std::max(m.max_evaluations[e], n);
    } else if (tag == "mismatch") {
      l >> m.mismatches;
    } else if (tag == "done") {
      m.done = true;
    }
  }
  m.pow = kCallMargin * std::max(powf_sweep, powf_insitu) * scale / repeat;
  m.sqrtf = kCallMargin * std::max(sqrtf_sweep, sqrtf_insitu) * scale / repeat;
  for (int e = 0; e < 2; ++e) {
    for (int s = 0; s < 3; ++s) {
      const std::vector<Cell>& c = cells[{e, s}];
      if (c.empty()) continue;
      an::StepCost& out = m.cost[e][s];
      if (s < 2) {  // forward Euler, RK4: no equation
        for (const Cell& x : c) out.fixed = std::max(out.fixed, kOtherMargin * x.max_other);
        continue;
      }
      // The least-squares slope of the largest other work against the evaluations.
      double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (const Cell& x : c) {
        if (x.evaluations < 1) continue;
        n += 1;
        sx += x.evaluations;
        sy += x.max_other;
        sxx += double(x.evaluations) * x.evaluations;
        sxy += x.evaluations * x.max_other;
      }
      const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      out.per_evaluation = kOtherMargin * slope;
      for (const Cell& x : c) {
        out.fixed = std::max(out.fixed, x.max_other - x.evaluations * out.per_evaluation);
      }
    }
  }
  return m;
}

const char* const kSchemeNames[] = {"forward-euler", "rk4", "semi-implicit"};
const Discretisation kSchemes[] = {Discretisation::kForwardEuler, Discretisation::kRk4,
                                   Discretisation::kSemiImplicit};

const an::StepCost& compiled(const an::TargetTiming& t, int estimator, int scheme) {
  const an::EstimatorCosts& c = estimator == 0 ? t.corrector : t.observer;
  return scheme == 0 ? c.forward_euler : scheme == 1 ? c.rk4 : c.semi_implicit;
}

/// Prints the measured constants beside the compiled ones and checks the compiled ones are at
/// least the measured ones: on the simulators, whose counts repeat exactly. A host's are wall
/// times, which move with the machine's load, so there (`hold` false) they are only printed.
void check_against(const Measured& m, const an::TargetTiming& t, bool hold = true) {
  ASSERT_TRUE(m.done);
  EXPECT_EQ(m.mismatches, 0) << "the recording build gave other results";
  EXPECT_GE(m.steps, 3000ul);
  // The adversarial states: the observer's all 22 evaluations, the corrector's 22 of 23.
  EXPECT_GE(m.max_evaluations[0], 22);
  EXPECT_GE(m.max_evaluations[1], 22);
  std::printf("[ %s ] %s, %lu steps; measured (compiled):\n", t.id, t.measured_how, m.steps);
  std::printf("  pow %.4g (%.4g) %s, sqrtf %.4g (%.4g)\n", m.pow, t.pow, t.unit, m.sqrtf, t.sqrtf);
  if (hold) {
    EXPECT_GE(t.pow, m.pow) << t.id;
    EXPECT_GE(t.sqrtf, m.sqrtf) << t.id;
  }
  for (int e = 0; e < 2; ++e) {
    for (int s = 0; s < 3; ++s) {
      const an::StepCost& c = compiled(t, e, s);
      std::printf("  %-9s %-13s other work fixed %.4g (%.4g) + per evaluation %.4g (%.4g)\n",
                  e == 0 ? "corrector" : "observer", kSchemeNames[s], m.cost[e][s].fixed, c.fixed,
                  m.cost[e][s].per_evaluation, c.per_evaluation);
      if (!hold) continue;
      EXPECT_GE(c.fixed, m.cost[e][s].fixed) << t.id << " " << e << " " << s;
      EXPECT_GE(c.per_evaluation, m.cost[e][s].per_evaluation) << t.id << " " << e << " " << s;
    }
  }
  for (int s = 0; s < 3; ++s) {
    std::printf("  %-13s worst six-channel step %.4g s (corrector %.4g, observer %.4g %s)\n",
                kSchemeNames[s], an::six_channel_step_s(t, kSchemes[s]),
                an::corrector_step_worst(t, kSchemes[s]), an::observer_step_worst(t, kSchemes[s]),
                t.unit);
  }
}

class FirmwareCost : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_tool("gcc")) GTEST_SKIP() << "gcc not found";
    const auto r = run_cli(
        {"export", "--format", "c-header", "--out", (dir_.path() / "decotune_params.h").string()});
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f :
         {"cost_probe.c", "probe_counted.c", "probe_fast_pow.c", "m4_startup.c", "m4.ld"}) {
      fs::copy_file(fs::path(DECOTUNE_SOURCE_DIR) / "tests" / "firmware_cost" / f, dir_.path() / f);
    }
    // The adversarial states: those of 50000 random ones per set with the most evaluations.
    ASSERT_TRUE(run_in(dir_.path(),
                       "gcc -std=c99 -O2 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=199309L "
                       "cost_probe.c probe_counted.c decotune_estimators.c -lm -o search "
                       "&& ./search search 50000 > adversarial.h"));
  }
  TempDir dir_;
  const std::string sources_ =
      " -Wall -Wextra -Werror -DPROBE_ADVERSARIAL -DPROBE_STATES=" + std::to_string(kStates) +
      " cost_probe.c probe_counted.c decotune_estimators.c";
  // The same with the firmware built as `export --fast-pow` writes it.
  const std::string fast_pow_sources_ =
      sources_ + " probe_fast_pow.c -DDECO_FAST_POW -DPROBE_FAST_POW";
};

TEST_F(FirmwareCost, Atmega2560CostsAreWithinTheCompiledModel) {
  if (!have_tool("avr-gcc") || !have_tool("simavr")) {
    GTEST_SKIP() << "avr-gcc or simavr not found (scripts/setup.sh installs them)";
  }
  for (const bool fast : {false, true}) {
    ASSERT_TRUE(run_in(dir_.path(), "avr-gcc -std=c99 -Os -mmcu=atmega2560" +
                                        (fast ? fast_pow_sources_ : sources_) +
                                        " -o probe.elf -lm"));
    ASSERT_TRUE(run_in(dir_.path(), "timeout 300 simavr -m atmega2560 -f 16000000 probe.elf",
                       "simavr.txt"));
    check_against(derive(read_all(dir_.path() / "simavr.txt"), 1.0),
                  fast ? an::kAtmega2560FastPow : an::kAtmega2560);
  }
}

TEST_F(FirmwareCost, CortexM4fInstructionCountsUnderQemuAreWithinTheCompiledModel) {
  if (!have_tool("arm-none-eabi-gcc") || !have_tool("qemu-system-arm")) {
    GTEST_SKIP() << "arm-none-eabi-gcc or qemu-system-arm not found (scripts/setup.sh installs "
                    "gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm)";
  }
  for (const bool fast : {false, true}) {
    ASSERT_TRUE(run_in(dir_.path(),
                       "arm-none-eabi-gcc -std=c99 -O2 -mcpu=cortex-m4 -mthumb "
                       "-mfloat-abi=hard -mfpu=fpv4-sp-d16 -DPROBE_M4 -nostartfiles "
                       "-specs=nosys.specs -T m4.ld m4_startup.c" +
                           (fast ? fast_pow_sources_ : sources_) + " -lm -o probe_m4.elf"));
    // -icount shift=10: one instruction every 1024 ns of virtual time, which SysTick counts at
    // the board's 25 MHz: 25.6 ticks an instruction, calibrated by a loop of known length.
    ASSERT_TRUE(run_in(dir_.path(),
                       "timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic "
                       "-monitor none -serial none -semihosting-config "
                       "enable=on,target=native -icount shift=10 -kernel probe_m4.elf",
                       "qemu.txt"));
    const std::string text = read_all(dir_.path() / "qemu.txt");
    std::smatch calib;
    ASSERT_TRUE(std::regex_search(text, calib, std::regex("calibration ([0-9]+) ticks for 8193")))
        << text.substr(0, 500);
    const double ticks_per_instruction = std::stod(calib[1]) / 8193.0;
    EXPECT_NEAR(ticks_per_instruction, 25.6, 0.1);
    check_against(derive(text, 1.0 / ticks_per_instruction),
                  fast ? an::kCortexM4fFastPow : an::kCortexM4f);
  }
}

TEST_F(FirmwareCost, HostProbeRunsAndAgreesWithTheRecordingBuild) {
  for (const bool fast : {false, true}) {
    ASSERT_TRUE(run_in(dir_.path(), "gcc -std=c99 -O2 -D_POSIX_C_SOURCE=199309L" +
                                        (fast ? fast_pow_sources_ : sources_) +
                                        " -lm -o probe_host && ./probe_host > host.txt"));
    // ns on a shared machine move with its load: the run proves the probe builds and agrees
    // with the recording build and prints the figures (docs/performance.md has the measured
    // ones); timings are not held in a test.
    check_against(derive(read_all(dir_.path() / "host.txt"), 1.0),
                  fast ? an::kHostFastPow : an::kHost, false);
  }
}

}  // namespace
}  // namespace decotune::cli
