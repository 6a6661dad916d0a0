// deco_fast_powf, the power function the reference C implementation uses with DECO_FAST_POW
// (`decotune export --fast-pow`, docs/firmware.md section 2.2): its relative error against pow in
// double over every float exponent band of x for the estimators' exponents, the paper preset's
// six channels stepped with it against powf, and on the ATmega2560 (avr-gcc, simavr at 16 MHz)
// its cycles against avr-libc's powf, the six-channel step with each and the code size of both.
// The C code is built into this program twice by tests/CMakeLists.txt (fast_pow_firmware.c).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "../firmware/decotune_estimators.h"
#include "cli_support.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"
#include "export.hpp"

extern "C" {
// tests/fast_pow_firmware.c: the library with DECO_FAST_POW (fast) and with powf (libm).
float deco_test_fast_pow(float x, float a);
float deco_test_libm_pow(float x, float a);
void deco_test_fast_corrector_init(deco_corrector_params_t* p, float k1, float k2, float alpha_c,
                                   float eps_c, float ts, uint8_t scheme);
void deco_test_libm_corrector_init(deco_corrector_params_t* p, float k1, float k2, float alpha_c,
                                   float eps_c, float ts, uint8_t scheme);
void deco_test_fast_observer_init(deco_observer_params_t* p, float k3, float k4, float alpha_o,
                                  float eps_o, uint8_t scheme);
void deco_test_libm_observer_init(deco_observer_params_t* p, float k3, float k4, float alpha_o,
                                  float eps_o, uint8_t scheme);
void deco_test_fast_corrector_step(const deco_corrector_params_t* p, deco_corrector_state_t* s,
                                   float y1, float y2, float dt);
void deco_test_libm_corrector_step(const deco_corrector_params_t* p, deco_corrector_state_t* s,
                                   float y1, float y2, float dt);
void deco_test_fast_observer_step(const deco_observer_params_t* p, deco_observer_state_t* s,
                                  float y2, float h, float dt);
void deco_test_libm_observer_step(const deco_observer_params_t* p, deco_observer_state_t* s,
                                  float y2, float h, float dt);
}

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::have_tool;
using test_support::read_all;
using test_support::run_cli;
using test_support::run_in;
using test_support::simavr_console_lines;
using test_support::TempDir;

/// The stated bound on deco_fast_powf's relative error where x^a is a normal float
/// (docs/firmware.md section 2.2): the result's rounding to 24 bits (2^-24 = 6.0e-8), the 2^f
/// polynomial in fixed point (6.5e-9) and ln 2 times the error of y = a log2 x, whose log2 m is
/// within 1.2e-9 and whose products within |a| 2^-30 + 2^-31.
double fast_pow_bound(double a) { return 7e-8 + 1.5e-9 * std::fabs(a); }

float from_bits(std::uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}
std::uint32_t to_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// The largest error seen for one exponent, and where.
struct Worst {
  double relative = 0;  ///< where x^a is a normal float
  float x = 0;
  double subnormal_units = 0;  ///< |r - x^a| in units of 2^-149 where x^a < FLT_MIN
  long checked = 0;
};

/// Checks deco_fast_powf(x, a) against pow in double (within 1 ulp of double, 1e-16 relative:
/// exact at float's scale): within fast_pow_bound(a) where x^a is normal; within half a
/// subnormal unit plus the bound where it is subnormal (so 0 below half the smallest subnormal);
/// +inf where x^a exceeds FLT_MAX by more than the bound, and at least FLT_MAX (1 - bound) where
/// it exceeds FLT_MAX by less.
void check_one(float x, float a, Worst& w) {
  const float r = deco_test_fast_pow(x, a);
  const double t = std::pow(static_cast<double>(x), static_cast<double>(a));
  const double bound = fast_pow_bound(a);
  const double rd = static_cast<double>(r);
  ++w.checked;
  if (t >= static_cast<double>(FLT_MIN) && t <= static_cast<double>(FLT_MAX)) {
    const double e = std::fabs(rd - t) / t;
    if (e > w.relative) {
      w.relative = e;
      w.x = x;
    }
    ASSERT_LE(e, bound) << "x = " << x << " (bits " << std::hex << to_bits(x) << std::dec
                        << "), a = " << a << ": " << r << " against " << t;
  } else if (t > static_cast<double>(FLT_MAX)) {
    if (t > static_cast<double>(FLT_MAX) * (1 + 2 * bound)) {
      ASSERT_TRUE(std::isinf(r) && r > 0) << "x = " << x << ", a = " << a << ": " << r;
    } else {
      ASSERT_GE(rd, static_cast<double>(FLT_MAX) * (1 - bound)) << "x = " << x << ", a = " << a;
    }
  } else {
    const double unit = std::ldexp(1.0, -149);
    const double e = std::fabs(rd - t);
    w.subnormal_units = std::max(w.subnormal_units, e / unit);
    ASSERT_LE(e, 0.5 * unit + bound * t)
        << "x = " << x << ", a = " << a << ": " << r << " against " << t;
  }
}

/// x over every float exponent band: each biased exponent 0 (subnormals) to 254 with the
/// mantissas at and next to the band's ends, at sqrt(2), 1.25, 1.5, 1.75 (where log2 changes its
/// reduction) and 24 spread by a multiplicative hash; then 20000 random positive finite floats.
std::vector<float> sweep_x() {
  std::vector<float> xs;
  const std::uint32_t fixed[] = {0x000000u, 0x000001u, 0x7fffffu, 0x7ffffeu, 0x3504f3u,
                                 0x3504f4u, 0x1fffffu, 0x200000u, 0x3fffffu, 0x400000u,
                                 0x5fffffu, 0x600000u, 0x123456u};
  for (std::uint32_t e = 0; e < 255; ++e) {
    for (std::uint32_t m : fixed) {
      if (e != 0 || m != 0) xs.push_back(from_bits((e << 23) | m));
    }
    for (std::uint32_t k = 1; k <= 24; ++k) {
      xs.push_back(from_bits((e << 23) | ((k * 2654435761u) >> 9)));
    }
  }
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<std::uint32_t> bits(1u, 0x7f7fffffu);
  for (int i = 0; i < 20000; ++i) xs.push_back(from_bits(bits(rng)));
  return xs;
}

TEST(FastPow, RelativeErrorWithinTheBoundOverEveryExponentBand) {
  // The estimators' exponents (docs/firmware.md section 2): the paper preset's rho = alpha_c /
  // (2 - alpha_c) = 0.1/1.9, alpha_c = 0.1, alpha_o = 0.6 and 0.5, 0.8, 1; the inverse map's
  // 1/alpha_c for alpha_c = 0.1 and 0.8; the constants' rho - 3 and 1/(1 - alpha_c) = 1/0.9.
  const std::vector<std::pair<std::string, float>> named = {{"rho 0.1/1.9", 0.1f / 1.9f},
                                                            {"0.1", 0.1f},
                                                            {"0.5", 0.5f},
                                                            {"0.6", 0.6f},
                                                            {"0.8", 0.8f},
                                                            {"1", 1.0f},
                                                            {"1/0.1", 1.0f / 0.1f},
                                                            {"1/0.8", 1.0f / 0.8f},
                                                            {"rho - 3", 0.1f / 1.9f - 3.0f},
                                                            {"1/0.9", 1.0f / 0.9f},
                                                            {"20", 20.0f}};
  const std::vector<float> xs = sweep_x();
  for (const auto& [name, a] : named) {
    Worst w;
    for (float x : xs) {
      check_one(x, a, w);
      if (::testing::Test::HasFatalFailure()) return;
    }
    std::printf(
        "[ a = %-11s ] %ld x: worst relative error %.3g (bound %.3g) at x = %.9g; "
        "subnormal results within %.2f units of 2^-149\n",
        name.c_str(), w.checked, w.relative, fast_pow_bound(a), static_cast<double>(w.x),
        w.subnormal_units);
  }
  // Random exponents in (0, 1] and [1, 20], on a tenth of the x (every 10th).
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> small(0.0f, 1.0f), large(1.0f, 20.0f);
  for (int group = 0; group < 2; ++group) {
    Worst worst;
    double worst_a = 0;
    for (int i = 0; i < 200; ++i) {
      float a = group == 0 ? small(rng) : large(rng);
      if (a == 0.0f) a = 1.0f;
      Worst w;
      for (std::size_t k = static_cast<std::size_t>(i) % 10; k < xs.size(); k += 10) {
        check_one(xs[k], a, w);
        if (::testing::Test::HasFatalFailure()) return;
      }
      // Relative to each exponent's own bound, to find the tightest.
      if (w.relative / fast_pow_bound(a) > worst.relative / fast_pow_bound(worst_a)) {
        worst = w;
        worst_a = a;
      }
    }
    std::printf(
        "[ 200 random a in %s ] closest to the bound: a = %.9g, relative error %.3g "
        "(bound %.3g) at x = %.9g\n",
        group == 0 ? "(0, 1]" : "[1, 20]", worst_a, worst.relative, fast_pow_bound(worst_a),
        static_cast<double>(worst.x));
  }
  // Every mantissa of one band for the largest exponent of the paper's set, 1/alpha_c = 10, on
  // [1, 2) (y = 10 log2 x up to 10: the polynomial for log2 weighs 10 times), and for the
  // smallest, rho, on [2^-100, 2^-99) (y = rho (e + log2 m) with e = -100: the exact a e).
  for (const auto& [a, band] : {std::pair{1.0f / 0.1f, 127u}, std::pair{0.1f / 1.9f, 27u}}) {
    Worst w;
    for (std::uint32_t m = 0; m < (1u << 23); ++m) {
      check_one(from_bits((band << 23) | m), a, w);
      if (::testing::Test::HasFatalFailure()) return;
    }
    std::printf("[ a = %.9g, every x in [2^%d, 2^%d) ] worst relative error %.3g at x = %.9g\n",
                static_cast<double>(a), static_cast<int>(band) - 127, static_cast<int>(band) - 126,
                w.relative, static_cast<double>(w.x));
  }
}

TEST(FastPow, SpecialArgumentsAndHugeExponentsFollowPowf) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // x = 0, +inf, NaN, 1 and a = 0, +-inf, NaN, a subnormal: as C99's powf (Annex F.9.4.4).
  EXPECT_EQ(deco_test_fast_pow(0.0f, 0.5f), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(-0.0f, 0.5f), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(0.0f, -2.5f), inf);
  EXPECT_EQ(deco_test_fast_pow(0.0f, 0.0f), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(inf, 0.1f), inf);
  EXPECT_EQ(deco_test_fast_pow(inf, -0.1f), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(inf, 0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(deco_test_fast_pow(nan, 0.5f)));
  EXPECT_EQ(deco_test_fast_pow(nan, 0.0f), 1.0f);
  EXPECT_TRUE(std::isnan(deco_test_fast_pow(2.0f, nan)));
  EXPECT_EQ(deco_test_fast_pow(1.0f, nan), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(1.0f, inf), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(2.0f, inf), inf);
  EXPECT_EQ(deco_test_fast_pow(0.5f, inf), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(2.0f, -inf), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(0.5f, -inf), inf);
  EXPECT_EQ(deco_test_fast_pow(3.0f, 0.0f), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(3.0f, -0.0f), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(FLT_MAX, 1e-45f), 1.0f);
  EXPECT_EQ(deco_test_fast_pow(1.0f, 0.37f), 1.0f);
  // A negative x: NaN for every a (powf gives a real result for an integer a; the estimators
  // pass |x| only).
  EXPECT_TRUE(std::isnan(deco_test_fast_pow(-2.0f, 0.5f)));
  EXPECT_TRUE(std::isnan(deco_test_fast_pow(-2.0f, 2.0f)));
  EXPECT_TRUE(std::isnan(deco_test_fast_pow(-inf, 2.0f)));
  // Results at the ends of the range: the largest and smallest normal and subnormal powers of 2.
  EXPECT_EQ(deco_test_fast_pow(2.0f, 127.0f), std::ldexp(1.0f, 127));
  EXPECT_EQ(deco_test_fast_pow(2.0f, 128.0f), inf);
  EXPECT_EQ(deco_test_fast_pow(2.0f, -126.0f), FLT_MIN);
  EXPECT_EQ(deco_test_fast_pow(2.0f, -149.0f), std::ldexp(1.0f, -149));
  EXPECT_EQ(deco_test_fast_pow(2.0f, -151.0f), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(FLT_MAX, 1.0f), FLT_MAX);
  EXPECT_EQ(deco_test_fast_pow(std::ldexp(1.0f, -149), 1.0f), std::ldexp(1.0f, -149));
  EXPECT_EQ(deco_test_fast_pow(FLT_MAX, 2.0f), inf);
  EXPECT_EQ(deco_test_fast_pow(FLT_MIN, 2.0f), 0.0f);
  EXPECT_EQ(deco_test_fast_pow(std::ldexp(1.0f, -149), -1.0f), inf);
  // |a| >= 2^15 (1/(1 - alpha_c) for alpha_c within 3e-5 of 1): y is formed for a 2^-k and
  // doubled k times; the bound still holds, |a| times looser, where the result is finite.
  for (float a : {32768.0f, -40000.0f, 1.0e6f, -3.0e7f, 1.0e9f}) {
    for (float x : {1.0f + 0x1p-23f, 1.0f - 0x1p-24f, 1.0f + 0x1p-20f, 1.0f - 0x1p-18f, 1.001f,
                    0.999f, 2.0f, 1e-30f, 1e30f}) {
      const double t = std::pow(static_cast<double>(x), static_cast<double>(a));
      const float r = deco_test_fast_pow(x, a);
      if (t >= static_cast<double>(FLT_MIN) && t <= static_cast<double>(FLT_MAX)) {
        EXPECT_LE(std::fabs(static_cast<double>(r) - t) / t, fast_pow_bound(a))
            << "x = " << x << ", a = " << a;
      } else if (t > static_cast<double>(FLT_MAX)) {
        EXPECT_EQ(r, inf) << "x = " << x << ", a = " << a;
      } else if (t < 0x1p-151) {
        EXPECT_EQ(r, 0.0f) << "x = " << x << ", a = " << a;
      }
    }
  }
}

/// The inputs of one step of the six channels: a triangle wave per channel with noise from a
/// 16-bit LCG, GPS-like jumps of 8 m on x, y, z over steps 60 to 99 and 600 to 629, and a NaN
/// position on x at step 150 (as tests/firmware_avr_test.cpp feeds the ATmega2560, longer).
struct Inputs {
  float y1[6], y2[6], h[6];
};
std::vector<Inputs> six_channel_inputs(int steps) {
  std::vector<Inputs> out(static_cast<std::size_t>(steps));
  std::uint16_t lcg = 12345u;
  for (int i = 0; i < steps; ++i) {
    for (int c = 0; c < 6; ++c) {
      lcg = static_cast<std::uint16_t>(lcg * 25173u + 13849u);
      const float noise = static_cast<float>(static_cast<int>(lcg >> 8) - 128) / 4096.0f;
      const int k = (i * (c + 3)) % 64;
      const int tri = (k < 32 ? k : 64 - k) - 16;
      const float scale = c < 3 ? 0.0625f : 0.00390625f;
      const bool jump = c < 3 && ((i >= 60 && i < 100) || (i >= 600 && i < 630));
      Inputs& in = out[static_cast<std::size_t>(i)];
      in.y1[c] = static_cast<float>(tri) * scale + 0.5f * noise + (jump ? 8.0f : 0.0f);
      in.y2[c] = (k < 32 ? 16.0f : -16.0f) * scale + noise;
      in.h[c] = 2.0f * noise - 0.25f;
    }
    if (i == 150) out[150].y1[0] = std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

/// Largest |fast - libm| of each estimate over a run, and the largest |libm|.
struct Gap {
  double dev[4] = {0, 0, 0, 0}, scale[4] = {0, 0, 0, 0};
  void add(int k, float fast, float libm) {
    dev[k] = std::max(dev[k], std::fabs(static_cast<double>(fast) - static_cast<double>(libm)));
    scale[k] = std::max(scale[k], std::fabs(static_cast<double>(libm)));
  }
  /// The largest deviation relative to (1 + the estimate's largest value).
  [[nodiscard]] double relative() const {
    double r = 0;
    for (int k = 0; k < 4; ++k) r = std::max(r, dev[k] / (1.0 + scale[k]));
    return r;
  }
};

TEST(FastPow, PaperPresetStepsWithFastPowStayNearPowf) {
  const presets::Preset paper = presets::load_preset("paper");
  const auto ts = static_cast<float>(paper.estimators.sample_period_s);
  deco_corrector_params_t cf[6], cl[6];
  deco_observer_params_t of[6], ol[6];
  int c = 0;
  for (Channel ch : kAllChannels) {
    const ChannelEstimators& e = paper.estimators[ch];
    const auto f = [](double v) { return static_cast<float>(v); };
    // Each build derives its constants with its own power (c1 = k1 eps_c^(rho - 3), z* = (Ts
    // c2)^(1/(1 - alpha_c))), as a flight stack that loads parameters does.
    deco_test_fast_corrector_init(&cf[c], f(e.corrector.k1), f(e.corrector.k2),
                                  f(e.corrector.alpha_c), f(e.corrector.eps_c), ts,
                                  DECO_SEMI_IMPLICIT);
    deco_test_libm_corrector_init(&cl[c], f(e.corrector.k1), f(e.corrector.k2),
                                  f(e.corrector.alpha_c), f(e.corrector.eps_c), ts,
                                  DECO_SEMI_IMPLICIT);
    deco_test_fast_observer_init(&of[c], f(e.observer.k3), f(e.observer.k4), f(e.observer.alpha_o),
                                 f(e.observer.eps_o), DECO_SEMI_IMPLICIT);
    deco_test_libm_observer_init(&ol[c], f(e.observer.k3), f(e.observer.k4), f(e.observer.alpha_o),
                                 f(e.observer.eps_o), DECO_SEMI_IMPLICIT);
    // The two powers of the corrector's constants agree to the bound (glibc's powf is within
    // half an ulp).
    const double b = fast_pow_bound(cl[c].z_exp) + 6e-8;
    EXPECT_LE(std::fabs(cf[c].c1 - cl[c].c1), b * cl[c].c1) << to_string(ch);
    EXPECT_LE(std::fabs(cf[c].z_star - cl[c].z_star), b * cl[c].z_star) << to_string(ch);
    ++c;
  }

  // Six channels over 1000 steps of the jumps and the NaN, from a zero state.
  constexpr int kSteps = 1000;
  const std::vector<Inputs> inputs = six_channel_inputs(kSteps);
  deco_corrector_state_t csf[6] = {}, csl[6] = {};
  deco_observer_state_t osf[6] = {}, osl[6] = {};
  Gap gap[6];
  for (const Inputs& in : inputs) {
    for (c = 0; c < 6; ++c) {
      deco_test_fast_corrector_step(&cf[c], &csf[c], in.y1[c], in.y2[c], ts);
      deco_test_libm_corrector_step(&cl[c], &csl[c], in.y1[c], in.y2[c], ts);
      deco_test_fast_observer_step(&of[c], &osf[c], in.y2[c], in.h[c], ts);
      deco_test_libm_observer_step(&ol[c], &osl[c], in.y2[c], in.h[c], ts);
      ASSERT_EQ(csf[c].flags, csl[c].flags);
      ASSERT_EQ(osf[c].flags, osl[c].flags);
      gap[c].add(0, csf[c].x1, csl[c].x1);
      gap[c].add(1, csf[c].x2, csl[c].x2);
      gap[c].add(2, osf[c].x3, osl[c].x3);
      gap[c].add(3, osf[c].x4, osl[c].x4);
    }
  }
  EXPECT_EQ(csl[0].flags, DECO_FLAG_BAD_INPUT);  // the NaN was skipped and flagged by both
  // The semi-implicit solve stops where its residual is at float precision or its bracket at
  // 8 FLT_EPSILON of its scale (docs/theory.md 4.2.1), and an ulp of a power can move which
  // evaluation stops it, as between AVR and host (tests/firmware_avr_test.cpp, bound 1e-4).
  // Measured 2.1e-5 of (1 + the estimate's largest value) (xh4 of y); bound 1e-4.
  c = 0;
  for (Channel ch : kAllChannels) {
    const Gap& g = gap[c++];
    EXPECT_LE(g.relative(), 1e-4) << to_string(ch);
    std::printf(
        "[ %-5s ] %d semi-implicit steps, fast pow against powf: max |diff| xh1 %.3g "
        "(of %.3g), xh2 %.3g (of %.3g), xh3 %.3g (of %.3g), xh4 %.3g (of %.3g); %.3g of "
        "1 + |value|\n",
        std::string(to_string(ch)).c_str(), kSteps, g.dev[0], g.scale[0], g.dev[1], g.scale[1],
        g.dev[2], g.scale[2], g.dev[3], g.scale[3], g.relative());
  }

  // Channel x over 60 s of gps-large-error's held measurements, as the simulator feeds them, at
  // the scenario's nominal values (the inputs docs/firmware.md's figures were measured on).
  const auto scenario =
      nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
  std::vector<std::array<float, 3>> trace;
  SimulationOptions options;
  options.duration_s = 60.0;
  options.trace = [&](const TraceSample& s) {
    trace.push_back({static_cast<float>(s.y1), static_cast<float>(s.y2), static_cast<float>(s.h)});
  };
  ASSERT_EQ(simulate(scenario, paper.estimators, options).status, SimulationStatus::kCompleted);
  ASSERT_GE(trace.size(), 6000u);
  deco_corrector_state_t xf = {}, xl = {};
  deco_observer_state_t yf = {}, yl = {};
  Gap g;
  for (const auto& in : trace) {
    deco_test_fast_corrector_step(&cf[0], &xf, in[0], in[1], ts);
    deco_test_libm_corrector_step(&cl[0], &xl, in[0], in[1], ts);
    deco_test_fast_observer_step(&of[0], &yf, in[1], in[2], ts);
    deco_test_libm_observer_step(&ol[0], &yl, in[1], in[2], ts);
    g.add(0, xf.x1, xl.x1);
    g.add(1, xf.x2, xl.x2);
    g.add(2, yf.x3, yl.x3);
    g.add(3, yf.x4, yl.x4);
  }
  EXPECT_EQ(xf.flags | yf.flags, 0);
  // The float library against the engine's double deviates by up to 3e-6 of the value here
  // (docs/firmware.md section 2.1); the two powers differ by less: measured 6.7e-7 of
  // (1 + the largest value), bound 3e-6.
  EXPECT_LE(g.relative(), 3e-6);
  std::printf(
      "[ gps-large-error, x ] %zu semi-implicit steps, fast pow against powf: max |diff| "
      "xh1 %.3g m (of %.3g), xh2 %.3g m/s (of %.3g), xh3 %.3g m/s (of %.3g), xh4 %.3g "
      "m/s^2 (of %.3g); %.3g of 1 + |value|\n",
      trace.size(), g.dev[0], g.scale[0], g.dev[1], g.scale[1], g.dev[2], g.scale[2], g.dev[3],
      g.scale[3], g.relative());
}

// ---------------------------------------------------------------------------------------------
// The export

TEST(ExportFastPow, CHeaderWritesTheEstimatorsWithDecoFastPowfAndSaysSo) {
  TempDir dir;
  const auto r = run_cli({"export", "--format", "c-header", "--fast-pow", "--out",
                          (dir.path() / "fast" / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto plain = run_cli({"export", "--format", "c-header", "--out",
                              (dir.path() / "libm" / "decotune_params.h").string()});
  ASSERT_EQ(plain.code, 0) << plain.err;
  const std::string firmware =
      read_all(fs::path(DECOTUNE_SOURCE_DIR) / "firmware" / "decotune_estimators.c");
  // The firmware's source after a comment and DECO_FAST_POW, defined before anything else.
  const std::string c = read_all(dir.path() / "fast" / "decotune_estimators.c");
  EXPECT_EQ(c, exported_estimators_c_text(true));
  EXPECT_TRUE(c.ends_with(firmware));
  const std::string prefix = c.substr(0, c.size() - firmware.size());
  EXPECT_NE(prefix.find("#ifndef DECO_FAST_POW\n#define DECO_FAST_POW 1\n#endif\n"),
            std::string::npos)
      << prefix;
  EXPECT_EQ(prefix.find("#include"), std::string::npos);
  EXPECT_EQ(read_all(dir.path() / "fast" / "decotune_estimators.h"),
            read_all(dir.path() / "libm" / "decotune_estimators.h"));
  EXPECT_EQ(read_all(dir.path() / "libm" / "decotune_estimators.c"), firmware);
  // The header's provenance names the power function.
  const std::string h = read_all(dir.path() / "fast" / "decotune_params.h");
  EXPECT_NE(h.find(" * pow: deco_fast_powf (exported with --fast-pow: decotune_estimators.c "
                   "defines DECO_FAST_POW;"),
            std::string::npos)
      << h;
  EXPECT_NE(
      read_all(dir.path() / "libm" / "decotune_params.h").find(" * pow: powf of the C library"),
      std::string::npos);
  EXPECT_LT(h.find(" * pow: "), h.find(" */"));

  if (!have_tool("gcc") || !have_tool("g++") || !have_tool("nm")) {
    GTEST_SKIP() << "gcc, g++ or nm not found";
  }
  // As C99 and as C++17, warning-free; the fast build calls no powf (nm -u lists what an object
  // needs from elsewhere), the plain one does; a build's own DECO_POWF still wins.
  const std::string c99 = "gcc -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion ";
  dir.write("fast/count.h", "float counted_powf(float x, float a);\n");
  ASSERT_TRUE(run_in(
      dir.path() / "fast",
      c99 +
          "-c decotune_estimators.c -o est.o && g++ -std=c++17 -Wall "
          "-Wextra -Werror -x c++ -c decotune_estimators.c -o est_cxx.o && " +
          c99 + "-DDECO_POWF=counted_powf -include count.h -c decotune_estimators.c -o own.o"));
  ASSERT_TRUE(run_in(dir.path() / "fast", "nm -u est.o est_cxx.o own.o", "nm.txt"));
  ASSERT_TRUE(run_in(dir.path() / "libm", c99 + "-c decotune_estimators.c -o est.o"));
  ASSERT_TRUE(run_in(dir.path() / "libm", "nm -u est.o", "nm.txt"));
  const std::string fast_nm = read_all(dir.path() / "fast" / "nm.txt");
  const std::string own = fast_nm.substr(fast_nm.find("own.o:"));
  EXPECT_EQ(fast_nm.substr(0, fast_nm.find("own.o:")).find("powf"), std::string::npos) << fast_nm;
  EXPECT_NE(own.find("counted_powf"), std::string::npos) << fast_nm;
  EXPECT_NE(read_all(dir.path() / "libm" / "nm.txt").find("powf"), std::string::npos);
}

TEST(ExportFastPow, FlightStackFormatsBundleTheEstimatorsWithDecoFastPowf) {
  TempDir dir;
  const std::string fast_c = exported_estimators_c_text(true);
  auto r = run_cli(
      {"export", "--format", "px4-module", "--fast-pow", "--out", (dir.path() / "m").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_all(dir.path() / "m" / "decotune_estimators.c"), fast_c);
  r = run_cli({"export", "--format", "ardupilot-library", "--fast-pow", "--out",
               (dir.path() / "AP_Decotune").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_all(dir.path() / "AP_Decotune" / "decotune_estimators.cpp"), fast_c);
  // Without the option, the firmware's source as it is.
  r = run_cli({"export", "--format", "px4-module", "--out", (dir.path() / "m2").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_all(dir.path() / "m2" / "decotune_estimators.c"), estimators_c_text());
  // The export's own function refuses the option for the formats without C code, as the command
  // line does (tests/bad_input_test.cpp).
  const presets::Preset paper = presets::load_preset("paper");
  ExportOptions options;
  options.fast_pow = true;
  for (ExportFormat f :
       {ExportFormat::kJson, ExportFormat::kPx4Params, ExportFormat::kArduPilotParam}) {
    EXPECT_FALSE(writes_c_code(f));
    EXPECT_THROW(export_files(paper.estimators, export_provenance(paper, "paper"), f,
                              dir.path() / "o.txt", options),
                 std::invalid_argument)
        << to_string(f);
  }
  for (ExportFormat f :
       {ExportFormat::kCHeader, ExportFormat::kPx4Module, ExportFormat::kArduPilotLibrary}) {
    EXPECT_TRUE(writes_c_code(f));
  }
}

// ---------------------------------------------------------------------------------------------
// On the ATmega2560

/// One program, built three ways: with -DSWEEP it times deco_fast_powf and powf (Timer1 at
/// prescaler 1) for the estimators' exponents of channel x over 60 x from subnormal to 1e38 and
/// prints both results' bits and cycles; with -DSTEPS it times the six-channel step of the
/// exported header under the three schemes, as tests/firmware_avr_test.cpp does. It includes
/// decotune_estimators.c to reach the static deco_fast_powf (defined when the export wrote it with
/// --fast-pow). On the host (no __AVR__) the cycles are 0.
constexpr const char* kProgram =
    R"PROGRAM(/* Times deco_fast_powf and powf (SWEEP) or the six-channel step (STEPS). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "decotune_params.h"
#include "decotune_estimators.c"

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

static uint32_t bits(float f) {
  uint32_t u;
  memcpy(&u, &f, sizeof u);
  return u;
}

volatile float v_in, v_out;

int main(void) {
#ifdef __AVR__
  UCSR0B = _BV(TXEN0);
  stdout = &uart_out;
  TCCR1A = 0;
  TCCR1B = _BV(CS10); /* Timer1 counts every CPU cycle */
  TIMSK1 = _BV(TOIE1);
  sei();
#endif
  uint32_t t0 = cycles_now();
  uint32_t t1 = cycles_now();
  const uint32_t overhead = t1 - t0;
  printf("overhead %lu\n", (unsigned long)overhead);
#ifdef SWEEP
  {
    static const deco_corrector_params_t kC = DECO_X_CORRECTOR;
    static const deco_observer_params_t kO = DECO_X_OBSERVER;
    const float as[6] = {kC.rho, kC.alpha_c, kO.alpha_o, kC.inv_alpha, kC.rho - 3.0f, kC.z_exp};
    for (uint8_t ai = 0; ai < 6; ++ai) {
      for (uint8_t i = 0; i < 60; ++i) {
        /* Biased exponents 0 (subnormal) and 1 to 237 in steps of 4, mantissas spread. */
        const uint32_t e = i == 0 ? 0u : 1u + 4u * (uint32_t)(i - 1);
        const uint32_t m = (uint32_t)((uint32_t)(i + 1u) * 2654435761u) >> 9;
        uint32_t xb = (e << 23) | m;
        float x, a = as[ai], rf, rp;
        uint32_t cf, cp;
        memcpy(&x, &xb, sizeof x);
        v_in = x;
        x = v_in;
        t0 = cycles_now();
        rf = deco_fast_powf(x, a);
        t1 = cycles_now();
        cf = t1 - t0 - overhead;
        v_out = rf;
        t0 = cycles_now();
        rp = powf(x, a);
        t1 = cycles_now();
        cp = t1 - t0 - overhead;
        v_out = rp;
        printf("P %u %08lx %08lx %08lx %08lx %lu %lu\n", (unsigned)ai, (unsigned long)bits(a),
               (unsigned long)xb, (unsigned long)bits(rf), (unsigned long)bits(rp),
               (unsigned long)cf, (unsigned long)cp);
      }
    }
  }
#endif
#ifdef STEPS
  {
    static const deco_corrector_params_t kC[6] = {DECO_X_CORRECTOR,   DECO_Y_CORRECTOR,
                                                  DECO_Z_CORRECTOR,   DECO_PSI_CORRECTOR,
                                                  DECO_THETA_CORRECTOR, DECO_PHI_CORRECTOR};
    static const deco_observer_params_t kO[6] = {DECO_X_OBSERVER,   DECO_Y_OBSERVER,
                                                 DECO_Z_OBSERVER,   DECO_PSI_OBSERVER,
                                                 DECO_THETA_OBSERVER, DECO_PHI_OBSERVER};
    static const uint8_t kSchemes[3] = {DECO_SEMI_IMPLICIT, DECO_FORWARD_EULER, DECO_RK4};
    for (uint8_t s = 0; s < 3; ++s) {
      deco_corrector_params_t cp[6];
      deco_observer_params_t op[6];
      deco_corrector_state_t cs[6] = {{0}};
      deco_observer_state_t os[6] = {{0}};
      uint16_t lcg = 12345u;
      uint32_t lo = 0xFFFFFFFFul, hi = 0, sum = 0;
      for (uint8_t c = 0; c < 6; ++c) {
        cp[c] = kC[c];
        op[c] = kO[c];
        cp[c].scheme = op[c].scheme = kSchemes[s];
      }
      for (uint16_t i = 0; i < 200; ++i) {
        float y1[6], y2[6], h[6];
        for (uint8_t c = 0; c < 6; ++c) {
          lcg = (uint16_t)(lcg * 25173u + 13849u);
          const float noise = (float)((int16_t)(lcg >> 8) - 128) * (1.0f / 4096.0f);
          const uint16_t k = (uint16_t)((i * (c + 3u)) % 64u);
          const int16_t tri = (int16_t)(k < 32u ? k : 64u - k) - 16;
          const float scale = c < 3 ? 0.0625f : 0.00390625f;
          const float jump = (c < 3 && i >= 60 && i < 100) ? 8.0f : 0.0f;
          y1[c] = (float)tri * scale + 0.5f * noise + jump;
          y2[c] = (k < 32u ? 16.0f : -16.0f) * scale + noise;
          h[c] = 2.0f * noise - 0.25f;
        }
        if (i == 150) y1[0] = NAN;
        const uint32_t start = cycles_now();
        for (uint8_t c = 0; c < 6; ++c) {
          deco_corrector_step(&cp[c], &cs[c], y1[c], y2[c], DECO_SAMPLE_PERIOD_S);
          deco_observer_step(&op[c], &os[c], y2[c], h[c], DECO_SAMPLE_PERIOD_S);
        }
        const uint32_t cycles = cycles_now() - start - overhead;
        if (cycles < lo) lo = cycles;
        if (cycles > hi) hi = cycles;
        sum += cycles;
      }
      printf("cycles %u %lu %lu %lu %08lx %08lx\n", (unsigned)s, (unsigned long)lo,
             (unsigned long)(sum / 200u), (unsigned long)hi, (unsigned long)bits(cs[0].x1),
             (unsigned long)bits(os[0].x4));
    }
  }
#endif
  printf("done\n");
#ifdef __AVR__
  cli();
  sleep_enable();
  sleep_cpu();
#endif
  return 0;
}
)PROGRAM";

struct PowSample {
  int exponent;
  std::uint32_t a, x, fast, libm;
  unsigned long fast_cycles, libm_cycles;
};
struct AvrRun {
  std::vector<PowSample> pows;
  std::map<int, std::vector<unsigned long>> steps;  // scheme: min, mean, max
  bool done = false;
};

AvrRun parse_run(const std::vector<std::string>& lines) {
  AvrRun run;
  for (const std::string& line : lines) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "P") {
      PowSample p{};
      std::string a, x, f, l;
      in >> p.exponent >> a >> x >> f >> l >> p.fast_cycles >> p.libm_cycles;
      p.a = static_cast<std::uint32_t>(std::stoul(a, nullptr, 16));
      p.x = static_cast<std::uint32_t>(std::stoul(x, nullptr, 16));
      p.fast = static_cast<std::uint32_t>(std::stoul(f, nullptr, 16));
      p.libm = static_cast<std::uint32_t>(std::stoul(l, nullptr, 16));
      run.pows.push_back(p);
    } else if (tag == "cycles") {
      int s;
      unsigned long lo, mean, hi;
      in >> s >> lo >> mean >> hi;
      run.steps[s] = {lo, mean, hi};
    } else if (tag == "done") {
      run.done = true;
    }
  }
  return run;
}

/// Relative error of `r` against pow in double where x^a is a normal float, else 0.
double normal_relative_error(float x, float a, float r) {
  const double t = std::pow(static_cast<double>(x), static_cast<double>(a));
  if (!(t >= static_cast<double>(FLT_MIN) && t <= static_cast<double>(FLT_MAX))) return 0;
  return std::fabs(static_cast<double>(r) - t) / t;
}

TEST(FastPow, Atmega2560CyclesAndSizeAgainstAvrLibcPowf) {
  if (!have_tool("avr-gcc") || !have_tool("simavr") || !have_tool("avr-size")) {
    GTEST_SKIP() << "avr-gcc, avr-size or simavr not found (scripts/setup.sh installs gcc-avr "
                    "avr-libc simavr)";
  }
  if (!have_tool("gcc")) GTEST_SKIP() << "gcc not found";
  TempDir dir;
  fs::create_directories(dir.path() / "fast");
  fs::create_directories(dir.path() / "libm");
  auto r = run_cli({"export", "--format", "c-header", "--fast-pow", "--out",
                    (dir.path() / "fast" / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  r = run_cli({"export", "--format", "c-header", "--out",
               (dir.path() / "libm" / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* v : {"fast", "libm"}) dir.write(std::string(v) + "/main.c", kProgram);
  const std::string avr = "avr-gcc -std=c99 -Os -mmcu=atmega2560 -Wall -Wextra -Werror ";
  ASSERT_TRUE(run_in(dir.path() / "fast",
                     avr + "-DSWEEP main.c -o sweep.elf -lm && " + avr +
                         "-DSTEPS main.c -o steps.elf -lm && " + avr +
                         "-c decotune_estimators.c -o est.o && avr-size est.o steps.elf"));
  const std::string fast_size = read_all(dir.path() / "fast" / "log.txt");
  ASSERT_TRUE(run_in(dir.path() / "libm",
                     avr + "-DSTEPS main.c -o steps.elf -lm && " + avr +
                         "-c decotune_estimators.c -o est.o && avr-size est.o steps.elf"));
  const std::string libm_size = read_all(dir.path() / "libm" / "log.txt");
  std::printf("[ avr-size, --fast-pow ]\n%s[ avr-size, powf ]\n%s", fast_size.c_str(),
              libm_size.c_str());
  // The same sweep on the host: deco_fast_powf is integer arithmetic, so its bits must agree.
  ASSERT_TRUE(run_in(dir.path() / "fast",
                     "gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -DSWEEP main.c -lm -o "
                     "host && ./host > host.txt"));
  for (const char* image : {"fast/sweep.elf", "fast/steps.elf", "libm/steps.elf"}) {
    ASSERT_TRUE(run_in(
        dir.path(), std::string("timeout 120 simavr -m atmega2560 -f 16000000 ") + image,
        fs::path(image).parent_path().string() + "/" + fs::path(image).stem().string() + ".txt"));
  }
  const AvrRun sweep = parse_run(simavr_console_lines(read_all(dir.path() / "fast" / "sweep.txt")));
  const AvrRun host = parse_run(simavr_console_lines(read_all(dir.path() / "fast" / "host.txt")));
  const AvrRun fast_steps =
      parse_run(simavr_console_lines(read_all(dir.path() / "fast" / "steps.txt")));
  const AvrRun libm_steps =
      parse_run(simavr_console_lines(read_all(dir.path() / "libm" / "steps.txt")));
  ASSERT_TRUE(sweep.done && host.done && fast_steps.done && libm_steps.done);
  ASSERT_EQ(sweep.pows.size(), 360u);
  ASSERT_EQ(host.pows.size(), sweep.pows.size());

  const char* const names[] = {"rho",       "alpha_c", "alpha_o",
                               "1/alpha_c", "rho - 3", "1/(1-alpha_c)"};
  unsigned long all_fast_sum = 0, all_libm_sum = 0, all_fast_max = 0, all_libm_max = 0;
  double all_fast_err = 0, all_libm_err = 0;
  for (int ai = 0; ai < 6; ++ai) {
    unsigned long fs_ = 0, ls = 0, fm = 0, lm = 0;
    double fe = 0, le = 0;
    int n = 0;
    for (std::size_t i = 0; i < sweep.pows.size(); ++i) {
      const PowSample& p = sweep.pows[i];
      if (p.exponent != ai) continue;
      ++n;
      const float x = from_bits(p.x), a = from_bits(p.a);
      EXPECT_EQ(p.fast, host.pows[i].fast) << "x = " << x << ", a = " << a;
      const double ef = normal_relative_error(x, a, from_bits(p.fast));
      EXPECT_LE(ef, fast_pow_bound(a)) << "x = " << x << ", a = " << a;
      fe = std::max(fe, ef);
      le = std::max(le, normal_relative_error(x, a, from_bits(p.libm)));
      fs_ += p.fast_cycles;
      ls += p.libm_cycles;
      fm = std::max(fm, p.fast_cycles);
      lm = std::max(lm, p.libm_cycles);
    }
    ASSERT_EQ(n, 60);
    EXPECT_LT(fs_, ls) << names[ai];
    EXPECT_LT(fm, lm) << names[ai];
    std::printf(
        "[ a = %-13s %.9g ] 60 x: cycles deco_fast_powf mean %lu max %lu, powf mean %lu "
        "max %lu; worst relative error where normal: fast %.3g, avr-libc powf %.3g\n",
        names[ai], static_cast<double>(from_bits(sweep.pows[static_cast<std::size_t>(60 * ai)].a)),
        fs_ / 60, fm, ls / 60, lm, fe, le);
    all_fast_sum += fs_;
    all_libm_sum += ls;
    all_fast_max = std::max(all_fast_max, fm);
    all_libm_max = std::max(all_libm_max, lm);
    all_fast_err = std::max(all_fast_err, fe);
    all_libm_err = std::max(all_libm_err, le);
  }
  std::printf(
      "[ all 360 ] cycles deco_fast_powf mean %lu max %lu, powf mean %lu max %lu (%.2f "
      "times the mean); worst relative error fast %.3g, avr-libc powf %.3g\n",
      all_fast_sum / 360, all_fast_max, all_libm_sum / 360, all_libm_max,
      static_cast<double>(all_libm_sum) / static_cast<double>(all_fast_sum), all_fast_err,
      all_libm_err);

  const char* const schemes[] = {"semi-implicit", "forward-euler", "rk4"};
  for (int s = 0; s < 3; ++s) {
    const auto& f = fast_steps.steps.at(s);
    const auto& l = libm_steps.steps.at(s);
    ASSERT_EQ(f.size(), 3u);
    ASSERT_EQ(l.size(), 3u);
    EXPECT_LT(f[1], l[1]) << schemes[s];
    std::printf(
        "[ %s ] six-channel step cycles with --fast-pow min %lu mean %lu max %lu (%.2f "
        "ms max at 16 MHz, %.1f Hz); with powf min %lu mean %lu max %lu (%.2f ms, %.1f Hz)\n",
        schemes[s], f[0], f[1], f[2], 1e3 * static_cast<double>(f[2]) / 16e6,
        16e6 / static_cast<double>(f[2]), l[0], l[1], l[2], 1e3 * static_cast<double>(l[2]) / 16e6,
        16e6 / static_cast<double>(l[2]));
  }
}

}  // namespace
}  // namespace decotune::cli
