// The exported firmware on the paper's flight computer (docs/firmware.md section 6): the
// paper preset's header and the reference C implementation built with avr-gcc for the
// ATmega2560, run under simavr at 16 MHz, its trace held to the same program built for the
// host with gcc, and the cycles of one six-channel step counted with Timer1.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

/// One program for both targets: the six channels of decotune_params.h stepped over 200 steps of
/// inputs that are small integers times powers of two (so AVR and host see the same floats, a
/// GPS-like jump of 8 m and a NaN reading among them) under the semi-implicit (the preset's),
/// forward Euler and RK4 schemes; every state printed as IEEE single bits. On the AVR, stdout
/// goes to UART0 and Timer1 (prescaler 1, overflows counted) times each six-channel step.
constexpr const char* kProgram =
    R"PROGRAM(/* Steps the six channels' correctors and observers of decotune_params.h over a fixed input
 * sequence under three schemes and prints every state as IEEE single bits; on the AVR it also
 * counts the cycles of each six-channel step with Timer1 at prescaler 1. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "decotune_params.h"

#ifdef __AVR__
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

static int uart_putchar(char c, FILE* stream) {
  (void)stream;
  loop_until_bit_is_set(UCSR0A, UDRE0);
  UDR0 = (uint8_t)c;
  return 0;
}
static FILE uart_out = FDEV_SETUP_STREAM(uart_putchar, NULL, _FDEV_SETUP_WRITE);
static volatile uint16_t overflows;
ISR(TIMER1_OVF_vect) { ++overflows; }
static uint32_t cycles_now(void) {
  uint8_t sreg = SREG;
  cli();
  uint16_t t = TCNT1;
  uint16_t ov = overflows;
  if ((TIFR1 & _BV(TOV1)) && t < 0x8000u) ++ov; /* an overflow not yet serviced */
  SREG = sreg;
  return ((uint32_t)ov << 16) | t;
}
#else
static uint32_t cycles_now(void) { return 0; }
#endif

#define STEPS 200
#define CHANNELS 6

static uint32_t bits(float f) {
  union { float f; uint32_t u; } v;
  v.f = f;
  return v.u;
}

int main(void) {
#ifdef __AVR__
  UCSR0B = _BV(TXEN0);
  stdout = &uart_out;
  TCCR1A = 0;
  TCCR1B = _BV(CS10); /* Timer1 counts every CPU cycle */
  TIMSK1 = _BV(TOIE1);
  sei();
#endif
  static const deco_corrector_params_t kC[CHANNELS] = {DECO_X_CORRECTOR,   DECO_Y_CORRECTOR,
                                                       DECO_Z_CORRECTOR,   DECO_PSI_CORRECTOR,
                                                       DECO_THETA_CORRECTOR, DECO_PHI_CORRECTOR};
  static const deco_observer_params_t kO[CHANNELS] = {DECO_X_OBSERVER,   DECO_Y_OBSERVER,
                                                      DECO_Z_OBSERVER,   DECO_PSI_OBSERVER,
                                                      DECO_THETA_OBSERVER, DECO_PHI_OBSERVER};
  static const uint8_t kSchemes[3] = {DECO_SEMI_IMPLICIT, DECO_FORWARD_EULER, DECO_RK4};
  uint32_t t0 = cycles_now();
  uint32_t t1 = cycles_now();
  const uint32_t overhead = t1 - t0;
  printf("overhead %lu\n", (unsigned long)overhead);
  for (uint8_t s = 0; s < 3; ++s) {
    deco_corrector_params_t cp[CHANNELS];
    deco_observer_params_t op[CHANNELS];
    deco_corrector_state_t cs[CHANNELS] = {{0}};
    deco_observer_state_t os[CHANNELS] = {{0}};
    for (uint8_t c = 0; c < CHANNELS; ++c) {
      cp[c] = kC[c];
      op[c] = kO[c];
      cp[c].scheme = op[c].scheme = kSchemes[s];
    }
    uint16_t lcg = 12345u;
    uint32_t min_cycles = 0xFFFFFFFFul, max_cycles = 0, sum_cycles = 0;
    for (uint16_t i = 0; i < STEPS; ++i) {
      /* Inputs: small integers times powers of two, so both platforms see the same floats. */
      float y1[CHANNELS], y2[CHANNELS], h[CHANNELS];
      for (uint8_t c = 0; c < CHANNELS; ++c) {
        lcg = (uint16_t)(lcg * 25173u + 13849u);
        const float noise = (float)((int16_t)(lcg >> 8) - 128) * (1.0f / 4096.0f);
        const uint16_t k = (uint16_t)((i * (c + 3u)) % 64u);
        const int16_t tri = (int16_t)(k < 32u ? k : 64u - k) - 16;
        const float scale = c < 3 ? 0.0625f : 0.00390625f;
        const float jump = (c < 3 && i >= 60 && i < 100) ? 8.0f : 0.0f; /* a GPS jump */
        y1[c] = (float)tri * scale + 0.5f * noise + jump;
        y2[c] = (k < 32u ? 16.0f : -16.0f) * scale + noise;
        h[c] = 2.0f * noise - 0.25f;
      }
      if (i == 150) y1[0] = NAN; /* skipped and flagged */
      const uint32_t start = cycles_now();
      for (uint8_t c = 0; c < CHANNELS; ++c) {
        deco_corrector_step(&cp[c], &cs[c], y1[c], y2[c], DECO_SAMPLE_PERIOD_S);
        deco_observer_step(&op[c], &os[c], y2[c], h[c], DECO_SAMPLE_PERIOD_S);
      }
      const uint32_t cycles = cycles_now() - start - overhead;
      if (cycles < min_cycles) min_cycles = cycles;
      if (cycles > max_cycles) max_cycles = cycles;
      sum_cycles += cycles;
      printf("S %u %u", (unsigned)s, (unsigned)i);
      for (uint8_t c = 0; c < CHANNELS; ++c) {
        printf(" %08lx %08lx %08lx %08lx %x", (unsigned long)bits(cs[c].x1),
               (unsigned long)bits(cs[c].x2), (unsigned long)bits(os[c].x3),
               (unsigned long)bits(os[c].x4), (unsigned)(cs[c].flags | (os[c].flags << 4)));
      }
      printf("\n");
    }
    printf("cycles %u %lu %lu %lu\n", (unsigned)s, (unsigned long)min_cycles,
           (unsigned long)(sum_cycles / STEPS), (unsigned long)max_cycles);
  }
  printf("done\n");
#ifdef __AVR__
  cli();
  sleep_enable();
  sleep_cpu();
#endif
  return 0;
}
)PROGRAM";

constexpr int kSteps = 200;
constexpr int kChannels = 6;
const char* const kSchemes[] = {"semi-implicit", "forward-euler", "rk4"};

float from_bits(const std::string& hex) {
  const auto u = static_cast<std::uint32_t>(std::stoul(hex, nullptr, 16));
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

struct Trace {
  // states[scheme][step]: per channel x1, x2, x3, x4 and the flags.
  std::map<int, std::map<int, std::vector<std::string>>> states;
  std::map<int, std::vector<unsigned long>> cycles;  // min, mean, max per scheme
  bool done = false;
};

Trace parse(const std::vector<std::string>& lines) {
  Trace t;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "S") {
      int s, i;
      in >> s >> i;
      std::vector<std::string> fields;
      for (std::string f; in >> f;) fields.push_back(f);
      t.states[s][i] = fields;
    } else if (tag == "cycles") {
      int s;
      unsigned long lo, mean, hi;
      in >> s >> lo >> mean >> hi;
      t.cycles[s] = {lo, mean, hi};
    } else if (tag == "done") {
      t.done = true;
    }
  }
  return t;
}

TEST(FirmwareAvr, Atmega2560TraceMatchesTheHostAndSixChannelStepCyclesAreCounted) {
  if (!have_tool("avr-gcc") || !have_tool("simavr") || !have_tool("avr-size")) {
    GTEST_SKIP() << "avr-gcc, avr-size or simavr not found (scripts/setup.sh installs gcc-avr "
                    "avr-libc simavr)";
  }
  if (!have_tool("gcc")) GTEST_SKIP() << "gcc not found";
  TempDir dir;
  const auto r = run_cli(
      {"export", "--format", "c-header", "--out", (dir.path() / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  dir.write("main.c", kProgram);
  // -Wdouble-promotion is left out for the AVR: there double is float, and avr-libc's INFINITY
  // and powf are double-typed, so it warns about conversions that do not exist on the target.
  ASSERT_TRUE(run_in(dir.path(),
                     "avr-gcc -std=c99 -Os -mmcu=atmega2560 -Wall -Wextra -Werror main.c "
                     "decotune_estimators.c -o fw.elf -lm "
                     "&& avr-gcc -std=c99 -Os -mmcu=atmega2560 -c decotune_estimators.c "
                     "-o est.o && avr-size fw.elf est.o"));
  std::printf("[ avr-size ]\n%s", read_all(dir.path() / "log.txt").c_str());
  ASSERT_TRUE(run_in(dir.path(),
                     "gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic main.c "
                     "decotune_estimators.c -lm -o host && ./host > host.txt"));
  // simavr prints the UART on stderr; it never exits by itself if the program spins, hence the
  // timeout (the program ends in cli(); sleep_cpu(), which simavr takes as the end).
  ASSERT_TRUE(
      run_in(dir.path(), "timeout 60 simavr -m atmega2560 -f 16000000 fw.elf", "simavr.txt"));
  const Trace avr = parse(simavr_console_lines(read_all(dir.path() / "simavr.txt")));
  const Trace host = parse(simavr_console_lines(read_all(dir.path() / "host.txt")));
  ASSERT_TRUE(avr.done) << read_all(dir.path() / "simavr.txt").substr(0, 2000);
  ASSERT_TRUE(host.done);

  for (int s = 0; s < 3; ++s) {
    ASSERT_EQ(avr.states.at(s).size(), static_cast<std::size_t>(kSteps)) << kSchemes[s];
    ASSERT_EQ(host.states.at(s).size(), static_cast<std::size_t>(kSteps)) << kSchemes[s];
    double worst = 0, worst_abs = 0;
    std::vector<double> dev(4 * kChannels, 0.0), scale(4 * kChannels, 0.0);
    for (int i = 0; i < kSteps; ++i) {
      const auto& a = avr.states.at(s).at(i);
      const auto& h = host.states.at(s).at(i);
      ASSERT_EQ(a.size(), static_cast<std::size_t>(5 * kChannels));
      ASSERT_EQ(h.size(), a.size());
      for (int c = 0; c < kChannels; ++c) {
        // The flags agree exactly: the NaN reading of step 150 is skipped on both.
        EXPECT_EQ(a[5 * c + 4], h[5 * c + 4]) << kSchemes[s] << " step " << i << " channel " << c;
        for (int k = 0; k < 4; ++k) {
          const double va = from_bits(a[5 * c + k]), vh = from_bits(h[5 * c + k]);
          ASSERT_TRUE(std::isfinite(va)) << kSchemes[s] << " step " << i;
          dev[4 * c + k] = std::max(dev[4 * c + k], std::fabs(va - vh));
          scale[4 * c + k] = std::max(scale[4 * c + k], std::fabs(vh));
        }
      }
    }
    for (int j = 0; j < 4 * kChannels; ++j) {
      worst = std::max(worst, dev[j] / (1.0 + scale[j]));
      worst_abs = std::max(worst_abs, dev[j]);
    }
    // Forward Euler and RK4 use only + - * / and powf/sqrtf once per term; avr-libc's powf is
    // not correctly rounded, so AVR and host differ by a few ulps per step, which the stable
    // estimators do not accumulate: measured 1.8e-7 of (1 + the largest value) (docs/firmware.md
    // section 6), bound 1e-6. The semi-implicit solve stops where its residual is at float
    // precision or its bracket at 8 FLT_EPSILON of its scale (docs/theory.md 4.2.1), and an ulp of
    // powf can move which evaluation stops it: measured 2.6e-5 of (1 + the largest value)
    // (7.1e-5 after the 8 m jump), bound 1e-4.
    const double bound = s == 0 ? 1e-4 : 1e-6;
    EXPECT_LE(worst, bound) << kSchemes[s];
    const auto& cyc = avr.cycles.at(s);
    ASSERT_EQ(cyc.size(), 3u);
    EXPECT_GT(cyc[0], 0ul);
    EXPECT_LE(cyc[0], cyc[1]);
    EXPECT_LE(cyc[1], cyc[2]);
    std::printf(
        "[ %s ] %d steps x 6 channels: max |avr - host| %.3g (%.3g of 1 + |value|); "
        "cycles per six-channel step min %lu mean %lu max %lu = %.2f ms max at 16 MHz, "
        "highest feasible rate %.1f Hz\n",
        kSchemes[s], kSteps, worst_abs, worst, cyc[0], cyc[1], cyc[2],
        1e3 * static_cast<double>(cyc[2]) / 16e6, 16e6 / static_cast<double>(cyc[2]));
  }
}

}  // namespace
}  // namespace decotune::cli
