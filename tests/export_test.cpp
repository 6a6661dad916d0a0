// decotune export and the reference C implementation under firmware/ (docs/firmware.md): the
// content of every format, the C header compiled by gcc and g++, and the C step functions run
// on the host against the engine's double-precision estimators.
#include "export.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "cli_support.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;
using test_support::files_in;
using test_support::read_all;
using test_support::run_cli;
using test_support::TempDir;

using test_support::have;
using test_support::lines_of;
using test_support::run_in;

/// The paper preset with k1 = 0 (fails the error rules corrector.range.k1 and .hurwitz).
std::string failing_preset_yaml() {
  presets::Preset p = presets::load_preset("paper");
  p.name = "k1-zero";
  for (auto& ch : p.estimators.channels) ch.corrector.k1 = 0.0;
  return presets::to_yaml(p);
}

const char* const kSchemeNames[] = {"forward-euler", "rk4", "semi-implicit",
                                    "semi-implicit at dt = Ts/2"};

TEST(ExportCHeader, PaperHeaderHasTheMacrosGuardsAndProvenance) {
  TempDir dir;
  const auto r = run_cli({"export", "--preset", "paper", "--format", "c-header", "--out",
                          (dir.path() / "fw" / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files_in(dir.path() / "fw"),
            (std::vector<std::string>{"decotune_estimators.c", "decotune_estimators.h",
                                      "decotune_params.h"}));
  const std::string h = read_all(dir.path() / "fw" / "decotune_params.h");
  EXPECT_NE(h.find("#ifndef DECOTUNE_PARAMS_H\n#define DECOTUNE_PARAMS_H\n"), std::string::npos);
  EXPECT_NE(h.find("#endif /* DECOTUNE_PARAMS_H */"), std::string::npos);
  EXPECT_NE(h.find("#include \"decotune_estimators.h\""), std::string::npos);
  EXPECT_NE(h.find("#define DECO_SAMPLE_PERIOD_S 0.00999999978f\n"), std::string::npos);
  for (const char* c : {"X", "Y", "Z", "PSI", "THETA", "PHI"}) {
    EXPECT_NE(h.find(std::string("#define DECO_") + c + "_CORRECTOR \\"), std::string::npos) << c;
    EXPECT_NE(h.find(std::string("#define DECO_") + c + "_OBSERVER \\"), std::string::npos) << c;
  }
  // k1, k2, alpha_c, eps_c = 1/1.2, rho = 0.1/1.9, c1 = k1 eps_c^(rho-3), c2 = k2 / eps_c^3,
  // 1/alpha_c, 1/(1 - alpha_c), Ts, z* = (alpha_c Ts c2)^(1/0.9) (docs/theory.md 2 and 4.2).
  EXPECT_NE(h.find("{ 1.0f, 30.0f, 0.100000001f, 0.833333313f, \\\n    0.0526315793f, "
                   "1.71149766f, 51.8400002f, \\\n    10.0f, 1.11111116f, 0.00999999978f, "
                   "0.0373121239f, DECO_SEMI_IMPLICIT }"),
            std::string::npos)
      << h;
  // k3, k4, alpha_o, eps_o = 1/1.1, d3 = k3/eps_o^2 = 24.2, d4 = k4/eps_o = 4.4, p = 0.8.
  EXPECT_NE(h.find("{ 20.0f, 4.0f, 0.600000024f, 0.909090936f, \\\n    24.2000008f, 4.4000001f, "
                   "0.800000012f, DECO_SEMI_IMPLICIT }"),
            std::string::npos);
  const std::string hash = fnv1a64_hex(presets::to_yaml(presets::load_preset("paper")));
  EXPECT_NE(h.find("preset: paper (from paper, content hash FNV-1a 64 " + hash + ")"),
            std::string::npos);
  EXPECT_NE(h.find("scenario: gps-large-error"), std::string::npos);
  EXPECT_NE(h.find("discretisation: semi-implicit, Ts = 0.01 s"), std::string::npos);
  EXPECT_NE(h.find("rules: no error-severity rule"), std::string::npos);
  EXPECT_EQ(read_all(dir.path() / "fw" / "decotune_estimators.h"),
            read_all(fs::path(DECOTUNE_SOURCE_DIR) / "firmware" / "decotune_estimators.h"));
  EXPECT_EQ(read_all(dir.path() / "fw" / "decotune_estimators.c"),
            read_all(fs::path(DECOTUNE_SOURCE_DIR) / "firmware" / "decotune_estimators.c"));
}

// Includes both headers, steps every channel; valid C99 and C++17 alike.
constexpr const char* kEveryChannel = R"c(#include "decotune_params.h"
#include "decotune_estimators.h"
#include <math.h>
int main(void) {
  const deco_corrector_params_t c[6] = {DECO_X_CORRECTOR, DECO_Y_CORRECTOR, DECO_Z_CORRECTOR,
      DECO_PSI_CORRECTOR, DECO_THETA_CORRECTOR, DECO_PHI_CORRECTOR};
  const deco_observer_params_t o[6] = {DECO_X_OBSERVER, DECO_Y_OBSERVER, DECO_Z_OBSERVER,
      DECO_PSI_OBSERVER, DECO_THETA_OBSERVER, DECO_PHI_OBSERVER};
  deco_corrector_params_t ci;
  deco_observer_params_t oi;
  int i, k;
  for (i = 0; i < 6; ++i) {
    deco_corrector_state_t sc = DECO_CORRECTOR_STATE_INIT;
    deco_observer_state_t so = DECO_OBSERVER_STATE_INIT;
    for (k = 0; k < 100; ++k) {
      deco_corrector_step(&c[i], &sc, 1.0f, 0.5f, DECO_SAMPLE_PERIOD_S);
      deco_observer_step(&o[i], &so, 0.5f, 0.1f, DECO_SAMPLE_PERIOD_S);
    }
    if (!(sc.x1 > 0.0f && sc.x2 > 0.0f && isfinite(so.x4)) || sc.flags || so.flags) return 1;
  }
  /* The run-time initialisers agree with the exported constants to float rounding. */
  deco_corrector_init(&ci, c[0].k1, c[0].k2, c[0].alpha_c, c[0].eps_c, DECO_SAMPLE_PERIOD_S,
                      c[0].scheme);
  deco_observer_init(&oi, o[0].k3, o[0].k4, o[0].alpha_o, o[0].eps_o, o[0].scheme);
  if (fabsf(ci.c1 - c[0].c1) > 1e-5f * c[0].c1 || fabsf(ci.c2 - c[0].c2) > 1e-5f * c[0].c2 ||
      fabsf(ci.z_star - c[0].z_star) > 1e-5f * c[0].z_star || ci.rho != c[0].rho ||
      fabsf(oi.d3 - o[0].d3) > 1e-5f * o[0].d3 || oi.d4 != o[0].d4 || oi.p != o[0].p)
    return 2;
  return 0;
}
)c";

TEST(ExportCHeader, CompilesAsC99AndAsCxx17AndStepsEveryChannel) {
  if (!have("gcc") || !have("g++")) GTEST_SKIP() << "gcc or g++ not found";
  TempDir dir;
  const auto r = run_cli(
      {"export", "--format", "c-header", "--out", (dir.path() / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  dir.write("main.c", kEveryChannel);
  dir.write("main.cpp", kEveryChannel);
  EXPECT_TRUE(run_in(dir.path(),
                     "gcc -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion "
                     "main.c decotune_estimators.c -lm -o c99 && ./c99"));
  // A C++ flight stack: its code includes the headers, the library is compiled as C ...
  EXPECT_TRUE(run_in(dir.path(),
                     "gcc -std=c99 -Wall -Wextra -Werror -pedantic -c decotune_estimators.c "
                     "-o est.o && g++ -std=c++17 -Wall -Wextra -Werror main.cpp est.o -o cxx "
                     "&& ./cxx"));
  // ... or as C++.
  EXPECT_TRUE(run_in(dir.path(),
                     "g++ -std=c++17 -Wall -Wextra -Werror -x c++ decotune_estimators.c "
                     "-x none main.cpp -o cxx2 && ./cxx2"));
}

TEST(ExportCHeader, FloatLiteralsRoundTrip) {
  EXPECT_EQ(float_literal(1.0), "1.0f");
  EXPECT_EQ(float_literal(-30.0), "-30.0f");
  EXPECT_EQ(float_literal(1e20), "1.00000002e+20f");
  for (double v : {0.1, 1.0 / 1.2, 51.84, 1.7114976, 3.0e-7, 0.481904626}) {
    const std::string s = float_literal(v);
    EXPECT_EQ(std::strtof(s.c_str(), nullptr), static_cast<float>(v)) << s;
  }
}

TEST(ExportCHeader, UserTextCannotEndACommentOrStartADirective) {
  EXPECT_EQ(sanitise_comment("a */ b\n#include <x>"), "a * / b #include <x>");
  EXPECT_EQ(sanitise_comment("/* ?\?/"), "/ * ? ?/");
  TempDir dir;
  presets::Preset p = presets::load_preset("paper");
  p.name = "evil*/name";
  p.description = "ends */ here\n#include <stdlib.h>\n#define DECO_SAMPLE_PERIOD_S 1.0f";
  const fs::path preset = dir.write("evil.yaml", presets::to_yaml(p));
  const fs::path out = dir.path() / "decotune_params.h";
  const auto r = run_cli(
      {"export", "--preset", preset.string(), "--format", "c-header", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string h = read_all(out);
  const std::string comment = h.substr(0, h.find("*/") + 2);
  EXPECT_EQ(comment.find("*/"), comment.size() - 2);  // the first */ ends the provenance
  EXPECT_NE(comment.find("ends * / here #include <stdlib.h> #define"), std::string::npos);
  EXPECT_NE(comment.find("evil* /name"), std::string::npos);
  int directives = 0;
  for (const std::string& line : lines_of(h)) {
    if (line.rfind('#', 0) == 0) {
      ++directives;
      EXPECT_TRUE(line.rfind("#ifndef", 0) == 0 || line.rfind("#define DECO", 0) == 0 ||
                  line.rfind("#include \"decotune_estimators.h\"", 0) == 0 ||
                  line.rfind("#include <math.h>", 0) == 0 || line.rfind("#endif", 0) == 0)
          << line;
    }
  }
  EXPECT_EQ(directives, 18);  // guards, two includes, Ts, 12 macros, endif
  if (!have("gcc")) GTEST_SKIP() << "gcc not found";
  dir.write("main.c", "#include \"decotune_params.h\"\nint main(void) { return 0; }\n");
  EXPECT_TRUE(run_in(dir.path(), "gcc -std=c99 -Wall -Wextra -Werror -pedantic -c main.c"));
}

// Constants beyond float's range: z* of an alpha_c near 1 (the semi-implicit corrector then
// always takes its w-branch) is written as INFINITY and the header still compiles; a gain
// constant that overflows (c2 = k2 / eps_c^3 with eps_c = 1e-14) is refused, naming it.
TEST(ExportCHeader, ConstantsBeyondFloatRange) {
  TempDir dir;
  presets::Preset p = presets::load_preset("paper");
  for (ChannelEstimators& e : p.estimators.channels) {
    e.corrector.alpha_c = 0.99;
    e.corrector.k2 = 300.0;
  }
  const fs::path near_one = dir.write("near-one.yaml", presets::to_yaml(p));
  const fs::path out = dir.path() / "fw" / "decotune_params.h";
  const auto r = run_cli(
      {"export", "--preset", near_one.string(), "--format", "c-header", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string h = read_all(out);
  EXPECT_NE(h.find("INFINITY"), std::string::npos);
  EXPECT_EQ(h.find("inf.0f"), std::string::npos);
  p.estimators[Channel::kY].corrector.eps_c = 1e-14;
  const fs::path tiny = dir.write("tiny.yaml", presets::to_yaml(p));
  const fs::path out2 = dir.path() / "fw2" / "decotune_params.h";
  const auto refused = run_cli(
      {"export", "--preset", tiny.string(), "--format", "c-header", "--out", out2.string()});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("channel y corrector: the derived constant c2"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(dir.path() / "fw2"));
  if (!have("gcc")) GTEST_SKIP() << "gcc not found";
  dir.write("fw/main.c",
            "#include \"decotune_params.h\"\nstatic const deco_corrector_params_t c "
            "= DECO_X_CORRECTOR;\nint main(void) { return (int)c.scheme - 2; }\n");
  EXPECT_TRUE(run_in(dir.path() / "fw", "gcc -std=c99 -Wall -Wextra -Werror -pedantic -c main.c"));
}

TEST(ExportJson, PaperParametersPerChannel) {
  TempDir dir;
  const fs::path out = dir.path() / "params.json";
  const auto r = run_cli({"export", "--format", "json", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(read_all(out));
  EXPECT_EQ(doc["preset"], "paper");
  EXPECT_EQ(doc["discretisation"], "semi-implicit");
  EXPECT_EQ(doc["sample_period_s"], 0.01);
  EXPECT_EQ(doc["failed_rules"].size(), 0u);
  ASSERT_EQ(doc["channels"].size(), 6u);
  for (const char* c : {"x", "y", "z", "psi", "theta", "phi"}) {
    const auto& ch = doc["channels"][c];
    EXPECT_EQ(ch["corrector"]["k1"], 1.0) << c;
    EXPECT_EQ(ch["corrector"]["k2"], 30.0);
    EXPECT_EQ(ch["corrector"]["alpha_c"], 0.1);
    EXPECT_DOUBLE_EQ(ch["corrector"]["eps_c"].get<double>(), 1.0 / 1.2);
    EXPECT_NEAR(ch["corrector"]["c2"].get<double>(), 51.84, 1e-12);
    EXPECT_EQ(ch["observer"]["k3"], 20.0);
    EXPECT_EQ(ch["observer"]["k4"], 4.0);
    EXPECT_EQ(ch["observer"]["alpha_o"], 0.6);
    EXPECT_NEAR(ch["observer"]["d3"].get<double>(), 24.2, 1e-12);
  }
}

TEST(ExportPx4, QGroundControlRowsOfRealParameters) {
  TempDir dir;
  const fs::path out = dir.path() / "decotune.params";
  const auto r = run_cli({"export", "--format", "px4-params", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(read_all(out));
  EXPECT_NE(std::find(lines.begin(), lines.end(), "# Vehicle-Id Component-Id Name Value Type"),
            lines.end());
  std::vector<std::string> rows;
  for (const auto& l : lines) {
    if (l.rfind('#', 0) != 0) rows.push_back(l);
  }
  ASSERT_EQ(rows.size(), 2u + 6u * 8u);
  const std::regex row(R"(1\t1\t([A-Z0-9_]+)\t([-+0-9.e]+)\t(9|6))");
  for (const auto& l : rows) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, row)) << l;
    EXPECT_LE(m[1].length(), 16) << l;
    EXPECT_EQ(m[3], m[1] == "DECO_SCHEME" ? "6" : "9") << l;
  }
  const auto has = [&](const std::string& l) {
    return std::find(rows.begin(), rows.end(), l) != rows.end();
  };
  EXPECT_TRUE(has("1\t1\tDECO_TS\t0.00999999978\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_SCHEME\t2\t6"));
  EXPECT_TRUE(has("1\t1\tDECO_X_K1\t1\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_Y_K2\t30\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_THE_ALPHA_C\t0.100000001\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_PSI_EPS_C\t0.833333313\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_PHI_K3\t20\t9"));
  EXPECT_TRUE(has("1\t1\tDECO_Z_EPS_O\t0.909090936\t9"));
}

TEST(ExportArduPilot, NameCommaValueLinesOfAtMostSixteenCharacterNames) {
  TempDir dir;
  const fs::path out = dir.path() / "decotune.param";
  const auto r = run_cli({"export", "--format", "ardupilot-param", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> rows;
  for (const auto& l : lines_of(read_all(out))) {
    if (l.rfind('#', 0) != 0) rows.push_back(l);
  }
  ASSERT_EQ(rows.size(), 50u);
  const std::regex row(R"(([A-Z0-9_]+),([-+0-9.e]+))");
  for (const auto& l : rows) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, row)) << l;
    EXPECT_LE(m[1].length(), 16) << l;
  }
  for (const char* l : {"DECO_TS,0.00999999978", "DECO_SCHEME,2", "DECO_X_K1,1",
                        "DECO_THE_ALPHA_O,0.600000024", "DECO_PHI_K4,4"}) {
    EXPECT_NE(std::find(rows.begin(), rows.end(), l), rows.end()) << l;
  }
}

TEST(ExportSafety, RefusesAFailingSetUnlessForcedAndRecordsTheRules) {
  TempDir dir;
  const fs::path preset = dir.write("k1zero.yaml", failing_preset_yaml());
  const fs::path out = dir.path() / "fw" / "decotune_params.h";
  auto r = run_cli(
      {"export", "--preset", preset.string(), "--format", "c-header", "--out", out.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("x corrector.range.k1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "fw"));  // nothing left behind
  EXPECT_EQ(files_in(dir.path()), std::vector<std::string>{"k1zero.yaml"});

  r = run_cli({"export", "--preset", preset.string(), "--format", "c-header", "--out", out.string(),
               "--force"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string h = read_all(out);
  EXPECT_NE(h.find("EXPORTED WITH --force: failed error-severity rules:"), std::string::npos);
  EXPECT_NE(h.find(" *   x corrector.range.k1: value 0, expected > 0"), std::string::npos) << h;
  EXPECT_NE(h.find(" *   phi corrector.hurwitz"), std::string::npos);
  EXPECT_EQ(files_in(dir.path() / "fw"),
            (std::vector<std::string>{"decotune_estimators.c", "decotune_estimators.h",
                                      "decotune_params.h"}));  // no temporary file left
}

TEST(ExportSafety, BadFlagsExitTwoNamingTheFlag) {
  TempDir dir;
  const std::string out = (dir.path() / "p.h").string();
  auto r = run_cli({"export", "--format", "yaml", "--out", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--format"), std::string::npos) << r.err;
  r = run_cli({"export", "--format", "json"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = run_cli({"export", "--format", "json", "--out", dir.path().string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = run_cli(
      {"export", "--format", "c-header", "--out", (dir.path() / "decotune_estimators.h").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
  r = run_cli({"export", "--preset", "no-such-preset", "--format", "json", "--out", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(files_in(dir.path()).empty());
}

// The host program of the equivalence test: reads y1 y2 h rows, runs channel x of the exported
// header under each discretisation from a zero state, prints the states and the powf calls per
// step, then checks NaN input and the zero state.
constexpr const char* kHostProgram = R"c(
#include <math.h>
#include <stdio.h>
#include "decotune_params.h"
static unsigned long powf_calls = 0;
float counted_powf(float x, float a) { ++powf_calls; return powf(x, a); }
#define MAX_STEPS 7000
static float in[MAX_STEPS][3];
int main(void) {
  static const deco_corrector_params_t cx = DECO_X_CORRECTOR;
  static const deco_observer_params_t ox = DECO_X_OBSERVER;
  const deco_corrector_params_t call[6] = {DECO_X_CORRECTOR, DECO_Y_CORRECTOR, DECO_Z_CORRECTOR,
      DECO_PSI_CORRECTOR, DECO_THETA_CORRECTOR, DECO_PHI_CORRECTOR};
  const deco_observer_params_t oall[6] = {DECO_X_OBSERVER, DECO_Y_OBSERVER, DECO_Z_OBSERVER,
      DECO_PSI_OBSERVER, DECO_THETA_OBSERVER, DECO_PHI_OBSERVER};
  FILE* f = fopen("inputs.txt", "r");
  FILE* o = fopen("outputs.txt", "w");
  int n = 0, k, scheme, i;
  if (!f || !o) return 1;
  while (n < MAX_STEPS && fscanf(f, "%f %f %f", &in[n][0], &in[n][1], &in[n][2]) == 3) ++n;
  for (scheme = 0; scheme < 3; ++scheme) {
    deco_corrector_params_t c = cx;
    deco_observer_params_t ob = ox;
    deco_corrector_state_t sc = {0};
    deco_observer_state_t so = {0};
    unsigned long pc, po;
    c.scheme = (uint8_t)scheme;
    ob.scheme = (uint8_t)scheme;
    powf_calls = 0;
    for (k = 0; k < n; ++k) deco_corrector_step(&c, &sc, in[k][0], in[k][1], DECO_SAMPLE_PERIOD_S);
    pc = powf_calls;
    powf_calls = 0;
    for (k = 0; k < n; ++k) deco_observer_step(&ob, &so, in[k][1], in[k][2], DECO_SAMPLE_PERIOD_S);
    po = powf_calls;
    fprintf(o, "powf %d %.6g %.6g\n", scheme, (double)pc / n, (double)po / n);
    /* rerun, printing every state */
    sc.x1 = sc.x2 = 0.0f; so.x3 = so.x4 = 0.0f;
    for (k = 0; k < n; ++k) {
      deco_corrector_step(&c, &sc, in[k][0], in[k][1], DECO_SAMPLE_PERIOD_S);
      deco_observer_step(&ob, &so, in[k][1], in[k][2], DECO_SAMPLE_PERIOD_S);
      fprintf(o, "%.9g %.9g %.9g %.9g\n", (double)sc.x1, (double)sc.x2, (double)so.x3,
              (double)so.x4);
    }
    if (sc.flags != 0 || so.flags != 0) return 2;
    {
      /* NaN input: state unchanged, flag set. */
      const deco_corrector_state_t before_c = sc;
      const deco_observer_state_t before_o = so;
      deco_corrector_step(&c, &sc, NAN, 1.0f, DECO_SAMPLE_PERIOD_S);
      deco_corrector_step(&c, &sc, 1.0f, NAN, DECO_SAMPLE_PERIOD_S);
      deco_observer_step(&ob, &so, NAN, 0.0f, DECO_SAMPLE_PERIOD_S);
      deco_observer_step(&ob, &so, 0.0f, NAN, DECO_SAMPLE_PERIOD_S);
      deco_observer_step(&ob, &so, 0.0f, 0.0f, NAN);
      if (sc.x1 != before_c.x1 || sc.x2 != before_c.x2 || so.x3 != before_o.x3 ||
          so.x4 != before_o.x4)
        return 3;
      if (sc.flags != DECO_FLAG_BAD_INPUT || so.flags != DECO_FLAG_BAD_INPUT) return 4;
    }
    {
      /* Zero state, zero input: stays exactly zero (no NaN from powf(0, a)), every channel. */
      for (i = 0; i < 6; ++i) {
        deco_corrector_params_t ci = call[i];
        deco_observer_params_t oi = oall[i];
        deco_corrector_state_t zc = {0};
        deco_observer_state_t zo = {0};
        ci.scheme = (uint8_t)scheme;
        oi.scheme = (uint8_t)scheme;
        for (k = 0; k < 10; ++k) {
          deco_corrector_step(&ci, &zc, 0.0f, 0.0f, DECO_SAMPLE_PERIOD_S);
          deco_observer_step(&oi, &zo, 0.0f, 0.0f, DECO_SAMPLE_PERIOD_S);
        }
        if (zc.x1 != 0.0f || zc.x2 != 0.0f || zo.x3 != 0.0f || zo.x4 != 0.0f || zc.flags ||
            zo.flags)
          return 5;
      }
    }
  }
  {
    /* Semi-implicit at dt = Ts/2, which is not the exported Ts: z* is computed from dt. */
    deco_corrector_params_t c = cx;
    deco_observer_params_t ob = ox;
    deco_corrector_state_t sc = {0};
    deco_observer_state_t so = {0};
    const float dt = 0.5f * DECO_SAMPLE_PERIOD_S;
    c.scheme = DECO_SEMI_IMPLICIT;
    ob.scheme = DECO_SEMI_IMPLICIT;
    powf_calls = 0;
    for (k = 0; k < n; ++k) {
      deco_corrector_step(&c, &sc, in[k][0], in[k][1], dt);
      deco_observer_step(&ob, &so, in[k][1], in[k][2], dt);
      fprintf(o, "%.9g %.9g %.9g %.9g\n", (double)sc.x1, (double)sc.x2, (double)so.x3,
              (double)so.x4);
    }
  }
  fclose(o);
  fclose(f);
  return 0;
}
)c";

// A tiny Arduino core for the host: micros() on a simulated clock, Serial to stdout.
constexpr const char* kArduinoShim = R"c(#pragma once
#include <math.h>
#include <stdio.h>
unsigned long micros();
struct HardwareSerialShim {
  void begin(long) {}
  void print(const char* s) { fputs(s, stdout); }
  void print(char c) { putchar(c); }
  void print(int v) { printf("%d", v); }
  void print(double v, int digits = 2) { printf("%.*f", digits, v); }
  template <class T> void println(T v) { print(v); putchar('\n'); }
};
extern HardwareSerialShim Serial;
)c";

constexpr const char* kArduinoMain = R"c(#include "Arduino.h"
HardwareSerialShim Serial;
static unsigned long now_us = 0;
unsigned long micros() { return now_us += 250u; }  /* a loop() pass takes 250 us */
void setup();
void loop();
int main() {
  setup();
  for (long i = 0; i < 40000; ++i) loop();  /* 10 s */
  return 0;
}
)c";

TEST(ExportArduino, ExampleSketchBuildsAndRunsOnAHostShim) {
  if (!have("gcc") || !have("g++")) GTEST_SKIP() << "gcc or g++ not found";
  TempDir dir;
  const fs::path sketch = dir.path() / "decotune_example";
  const auto r =
      run_cli({"export", "--format", "c-header", "--out", (sketch / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  fs::copy_file(
      fs::path(DECOTUNE_SOURCE_DIR) / "firmware" / "examples" / "arduino" / "decotune_example.ino",
      sketch / "decotune_example.ino");
  dir.write("Arduino.h", kArduinoShim);
  dir.write("main.cpp", kArduinoMain);
  // As the Arduino build does: the .c as C, the sketch as C++ with Arduino.h included first.
  ASSERT_TRUE(run_in(dir.path(),
                     "gcc -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion -c "
                     "decotune_example/decotune_estimators.c -o est.o && g++ -std=gnu++17 -Wall "
                     "-Wextra -Werror -I. -include Arduino.h -x c++ "
                     "decotune_example/decotune_example.ino -x none main.cpp est.o -o sketch "
                     "&& ./sketch > serial.txt"));
  const std::string serial = read_all(dir.path() / "serial.txt");
  const std::vector<std::string> lines = lines_of(serial);
  EXPECT_EQ(serial.find("fault"), std::string::npos) << serial;
  ASSERT_EQ(lines.size(), 21u);  // twice a second, t = 0 to 10 s
  // t xh1 xh2 xh4 at t = 10 s: on the circle x = 2 sin t, x' = 2 cos t, no uncertainty.
  float t, x1, x2, x4;
  ASSERT_EQ(std::sscanf(lines.back().c_str(), "%f %f %f %f", &t, &x1, &x2, &x4), 4);
  EXPECT_NEAR(t, 10.0, 1e-3);
  EXPECT_NEAR(x1, 2.0 * std::sin(10.0), 0.05);
  EXPECT_NEAR(x2, 2.0 * std::cos(10.0), 0.05);
  EXPECT_NEAR(x4, 0.0, 0.05);
}

struct Deviation {
  double position = 0, velocity = 0, observer_velocity = 0, uncertainty = 0;
};

TEST(ExportFirmware, CStepsFollowTheEnginesDoublePrecisionEstimators) {
  if (!have("gcc")) GTEST_SKIP() << "gcc not found";
  TempDir dir;
  const auto r = run_cli(
      {"export", "--format", "c-header", "--out", (dir.path() / "decotune_params.h").string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // 60 s of gps-large-error's held measurements (100 Hz), as the simulator feeds the estimators,
  // at the scenario's nominal values (the inputs docs/firmware.md's figures were measured on).
  const presets::Preset paper = presets::load_preset("paper");
  const auto scenario =
      nominal(std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error")));
  struct Input {
    float y1, y2, h;
  };
  std::vector<Input> inputs;
  SimulationOptions options;
  options.duration_s = 60.0;
  options.trace = [&](const TraceSample& s) {
    inputs.push_back({static_cast<float>(s.y1), static_cast<float>(s.y2), static_cast<float>(s.h)});
  };
  const SimulationResult sim = simulate(scenario, paper.estimators, options);
  ASSERT_EQ(sim.status, SimulationStatus::kCompleted);
  ASSERT_GE(inputs.size(), 6000u);
  {
    std::ofstream f(dir.path() / "inputs.txt");
    char line[128];
    for (const Input& in : inputs) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", static_cast<double>(in.y1),
                    static_cast<double>(in.y2), static_cast<double>(in.h));
      f << line;
    }
  }
  dir.write("main.c", kHostProgram);
  dir.write("count.h", "float counted_powf(float x, float a);\n");
  // The library as the firmware compiles it, with powf counted.
  ASSERT_TRUE(run_in(dir.path(),
                     "gcc -std=c99 -Wall -Wextra -Werror -pedantic -Wdouble-promotion -O2 "
                     "-DDECO_POWF=counted_powf -include count.h -c decotune_estimators.c "
                     "&& gcc -std=c99 -Wall -Wextra -Werror -O2 -c main.c "
                     "&& gcc decotune_estimators.o main.o -lm -o host && ./host"));
  std::ifstream out(dir.path() / "outputs.txt");
  const double ts = paper.estimators.sample_period_s;
  const ChannelEstimators& x = paper.estimators[Channel::kX];
  const SignalCorrector corrector(x.corrector);
  const UncertaintyObserver observer(x.observer);
  // The three schemes at Ts, then the semi-implicit one at dt = Ts/2 (index 3).
  for (int scheme = 0; scheme < 4; ++scheme) {
    double powf_c = 0, powf_o = 0;
    if (scheme < 3) {
      std::string tag;
      int id;
      out >> tag >> id >> powf_c >> powf_o;
      ASSERT_EQ(tag, "powf");
      ASSERT_EQ(id, scheme);
    }
    const auto d = static_cast<Discretisation>(scheme < 3 ? scheme : 2);
    const double dt = scheme < 3 ? ts : static_cast<double>(0.5f * static_cast<float>(ts));
    CorrectorState cs;
    ObserverState os;
    Deviation dev, scale;
    for (const Input& in : inputs) {
      corrector.step(cs, in.y1, in.y2, dt, d);
      observer.step(os, in.y2, in.h, dt, d);
      double c1, c2, o3, o4;
      out >> c1 >> c2 >> o3 >> o4;
      dev.position = std::max(dev.position, std::fabs(c1 - cs.x1));
      dev.velocity = std::max(dev.velocity, std::fabs(c2 - cs.x2));
      dev.observer_velocity = std::max(dev.observer_velocity, std::fabs(o3 - os.x3));
      dev.uncertainty = std::max(dev.uncertainty, std::fabs(o4 - os.x4));
      scale.position = std::max(scale.position, std::fabs(cs.x1));
      scale.velocity = std::max(scale.velocity, std::fabs(cs.x2));
      scale.observer_velocity = std::max(scale.observer_velocity, std::fabs(os.x3));
      scale.uncertainty = std::max(scale.uncertainty, std::fabs(os.x4));
    }
    ASSERT_TRUE(out.good());
    // Float carries 24 bits (2^-24 = 6e-8 relative); 6000 steps of rounding that adds up like a
    // random walk give about sqrt(6000) 6e-8 = 5e-6 of the signal's scale. Measured (docs/
    // firmware.md): at most 2.5e-5 m on xh1 of 8.8 m (semi-implicit), 3e-6 relative; the bound
    // is 1e-5 of (1 + the largest value), with a margin of 4 over the worst measured.
    const auto bound = [](double s) { return 1e-5 * (1.0 + s); };
    EXPECT_LE(dev.position, bound(scale.position)) << kSchemeNames[scheme];
    EXPECT_LE(dev.velocity, bound(scale.velocity)) << kSchemeNames[scheme];
    EXPECT_LE(dev.observer_velocity, bound(scale.observer_velocity)) << kSchemeNames[scheme];
    EXPECT_LE(dev.uncertainty, bound(scale.uncertainty)) << kSchemeNames[scheme];
    std::printf(
        "[ %s ] %zu steps: max |float - double| xh1 %.3g m (of %.3g), xh2 %.3g m/s (of %.3g), "
        "xh3 %.3g m/s (of %.3g), xh4 %.3g m/s^2 (of %.3g); powf per step (0: not counted): "
        "corrector %.3g, observer %.3g\n",
        kSchemeNames[scheme], inputs.size(), dev.position, scale.position, dev.velocity,
        scale.velocity, dev.observer_velocity, scale.observer_velocity, dev.uncertainty,
        scale.uncertainty, powf_c, powf_o);
  }
}

}  // namespace
}  // namespace decotune::cli
