// decotune export --format px4-module / ardupilot-library (docs/firmware.md section 3): the
// parameters they declare are exactly those of the .params / .param files, with the exported
// defaults and ranges; the generated sources compile against small stubs of the PX4 and
// ArduPilot APIs they use and step the estimators with the parameters they read. Also
// --vehicle-id, and every format's numbers under a comma locale.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/presets/presets.hpp"
#include "export.hpp"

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

struct ParamRow {
  std::string name;
  std::string value;  // as written
  int type;           // 9 REAL32, 6 INT32
};

/// The rows of a .params file, checking each has the vehicle id `vehicle_id`.
std::vector<ParamRow> params_rows(const std::string& text, int vehicle_id) {
  std::vector<ParamRow> rows;
  const std::regex row(R"(([0-9]+)\t1\t([A-Z0-9_]+)\t([-+0-9.e]+)\t(9|6))");
  for (const std::string& l : lines_of(text)) {
    if (l.empty() || l[0] == '#') continue;
    std::smatch m;
    EXPECT_TRUE(std::regex_match(l, m, row)) << l;
    if (m.empty()) continue;
    EXPECT_EQ(std::stoi(m[1]), vehicle_id) << l;
    rows.push_back({m[2], m[3], std::stoi(m[4])});
  }
  return rows;
}

std::vector<ParamRow> paper_params(const TempDir& dir) {
  const fs::path out = dir.path() / "decotune.params";
  const auto r = run_cli({"export", "--format", "px4-params", "--out", out.string()});
  EXPECT_EQ(r.code, 0) << r.err;
  return params_rows(read_all(out), 1);
}

float as_float(const std::string& s) { return std::strtof(s.c_str(), nullptr); }

TEST(ExportPx4Module, ModuleYamlDeclaresExactlyTheParamsFileParameters) {
  TempDir dir;
  const std::vector<ParamRow> rows = paper_params(dir);
  ASSERT_EQ(rows.size(), 50u);
  const fs::path module = dir.path() / "px4" / "decotune";
  const auto r = run_cli({"export", "--format", "px4-module", "--out", module.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files_in(module), (std::vector<std::string>{
                                  "CMakeLists.txt", "Kconfig", "decotune_estimators.c",
                                  "decotune_estimators.h", "decotune_module.cpp", "module.yaml"}));
  EXPECT_EQ(read_all(module / "decotune_estimators.c"), estimators_c_text());
  const YAML::Node yaml = YAML::LoadFile((module / "module.yaml").string());
  EXPECT_EQ(yaml["module_name"].as<std::string>(), "decotune");
  ASSERT_TRUE(yaml["parameters"].IsSequence());
  ASSERT_EQ(yaml["parameters"].size(), 1u);
  const YAML::Node group = yaml["parameters"][0];
  EXPECT_EQ(group["group"].as<std::string>(), "decotune");
  const YAML::Node defs = group["definitions"];
  ASSERT_TRUE(defs.IsMap());
  std::vector<std::string> names;
  for (const auto& kv : defs) names.push_back(kv.first.as<std::string>());
  std::vector<std::string> row_names;
  for (const ParamRow& p : rows) row_names.push_back(p.name);
  EXPECT_EQ(names, row_names);  // the same parameters, in the same order
  for (const ParamRow& p : rows) {
    SCOPED_TRACE(p.name);
    const YAML::Node d = defs[p.name];
    ASSERT_TRUE(d.IsMap());
    EXPECT_LE(p.name.size(), 16u);
    EXPECT_FALSE(d["description"]["short"].as<std::string>().empty());
    EXPECT_FALSE(d["description"]["long"].as<std::string>().empty());
    if (p.type == 6) {
      EXPECT_EQ(d["type"].as<std::string>(), "enum");
      EXPECT_EQ(d["default"].as<int>(), std::stoi(p.value));
      EXPECT_EQ(d["values"].size(), 3u);
      continue;
    }
    EXPECT_EQ(d["type"].as<std::string>(), "float");
    // The default is the exported value, to the float.
    EXPECT_EQ(d["default"].as<float>(), as_float(p.value));
    const float min = d["min"].as<float>();
    EXPECT_GT(min, 0.0f);  // k > 0, alpha and eps in (0, 1), Ts > 0
    EXPECT_LE(min, as_float(p.value));
    const bool fraction =
        p.name.find("ALPHA") != std::string::npos || p.name.find("EPS") != std::string::npos;
    EXPECT_EQ(d["max"].IsDefined(), fraction);
    if (fraction) {
      EXPECT_LT(d["max"].as<float>(), 1.0f);
      EXPECT_GE(d["max"].as<float>(), as_float(p.value));
    }
    EXPECT_EQ(d["unit"].IsDefined(), p.name == "DECO_TS");
    if (p.name == "DECO_TS") {
      EXPECT_EQ(d["unit"].as<std::string>(), "s");
    }
  }
  const std::string cmake = read_all(module / "CMakeLists.txt");
  EXPECT_NE(cmake.find("px4_add_module("), std::string::npos);
  EXPECT_NE(cmake.find("MODULE_CONFIG\n\t\tmodule.yaml"), std::string::npos);
  EXPECT_NE(cmake.find("decotune_estimators.c"), std::string::npos);
}

/// Small stand-ins for the PX4 headers the module includes: enough API to compile it and run
/// it on the host, the parameter values coming from g_stub_params (in module.yaml's order).
void write_px4_stubs(const TempDir& dir, const std::vector<std::string>& names) {
  fs::create_directories(dir.path() / "stubs/px4_platform_common/px4_work_queue");
  fs::create_directories(dir.path() / "stubs/uORB/topics");
  std::string enums;
  for (const std::string& n : names) enums += n + ", ";
  dir.write("stubs/px4_platform_common/module_params.h", R"(#pragma once
#include <cstdint>
namespace px4 { enum class params : int { )" + enums + R"(COUNT }; }
extern float g_stub_params[];
template <px4::params P> struct ParamFloat { float get() const { return g_stub_params[(int)P]; } };
template <px4::params P> struct ParamInt { int32_t get() const { return (int32_t)g_stub_params[(int)P]; } };
class ModuleParams {
 public:
  explicit ModuleParams(ModuleParams*) {}
  virtual ~ModuleParams() = default;
 protected:
  void updateParams() {}
};
#define DECO_PARENS ()
#define DECO_EXPAND(...) DECO_EXPAND3(DECO_EXPAND3(DECO_EXPAND3(DECO_EXPAND3(__VA_ARGS__))))
#define DECO_EXPAND3(...) DECO_EXPAND2(DECO_EXPAND2(DECO_EXPAND2(DECO_EXPAND2(__VA_ARGS__))))
#define DECO_EXPAND2(...) DECO_EXPAND1(DECO_EXPAND1(DECO_EXPAND1(DECO_EXPAND1(__VA_ARGS__))))
#define DECO_EXPAND1(...) __VA_ARGS__
#define DECO_FOR_EACH(...) __VA_OPT__(DECO_EXPAND(DECO_FOR_EACH_HELPER(__VA_ARGS__)))
#define DECO_FOR_EACH_HELPER(a1, ...) DECO_DECLARE a1; __VA_OPT__(DECO_FOR_EACH_AGAIN DECO_PARENS (__VA_ARGS__))
#define DECO_FOR_EACH_AGAIN() DECO_FOR_EACH_HELPER
#define DECO_DECLARE(...) __VA_ARGS__
#define DEFINE_PARAMETERS(...) DECO_FOR_EACH(__VA_ARGS__)
)");
  dir.write("stubs/px4_platform_common/module.h", R"(#pragma once
#include <atomic>
#include <cstdio>
#define PX4_OK 0
#define PX4_ERROR (-1)
#define __EXPORT
#define PX4_INFO(...) (std::printf(__VA_ARGS__), std::printf("\n"))
#define PX4_WARN(...) PX4_INFO(__VA_ARGS__)
#define PX4_ERR(...) PX4_INFO(__VA_ARGS__)
#define PRINT_MODULE_DESCRIPTION(x) ((void)(x))
#define PRINT_MODULE_USAGE_NAME(a, b) ((void)(a), (void)(b))
#define PRINT_MODULE_USAGE_COMMAND(a) ((void)(a))
#define PRINT_MODULE_USAGE_DEFAULT_COMMANDS() ((void)0)
static constexpr int task_id_is_work_queue = -2;
template <class T> class ModuleBase {
 public:
  virtual ~ModuleBase() = default;
  static int main(int argc, char* argv[]) { return T::task_spawn(argc, argv); }
  virtual int print_status() { return 0; }
 protected:
  bool should_exit() const { return false; }
  void exit_and_cleanup() {}
  static std::atomic<T*> _object;
  static int _task_id;
};
template <class T> std::atomic<T*> ModuleBase<T>::_object{nullptr};
template <class T> int ModuleBase<T>::_task_id = -1;
)");
  dir.write("stubs/px4_platform_common/px4_work_queue/ScheduledWorkItem.hpp", R"(#pragma once
#include <cstdint>
namespace px4 {
namespace wq_configurations { struct wq_config_t { const char* name; }; inline constexpr wq_config_t lp_default{"lp_default"}; }
class ScheduledWorkItem {
 public:
  ScheduledWorkItem(const char*, const wq_configurations::wq_config_t&) {}
  virtual ~ScheduledWorkItem() = default;
  void ScheduleOnInterval(uint32_t us) { interval_us = us; }
  void ScheduleClear() {}
  uint32_t interval_us = 0;
 protected:
  virtual void Run() = 0;
};
}
)");
  dir.write("stubs/uORB/SubscriptionInterval.hpp", R"(#pragma once
#include <cstdint>
namespace time_literals { constexpr uint64_t operator""_s(unsigned long long s) { return s * 1000000ULL; } }
#define ORB_ID(name) (#name)
namespace uORB {
class SubscriptionInterval {
 public:
  SubscriptionInterval(const char*, uint64_t) {}
  bool updated() { return false; }
  template <class T> bool copy(T*) { return false; }
};
}
)");
  dir.write(
      "stubs/uORB/topics/parameter_update.h",
      "#pragma once\n#include <cstdint>\nstruct parameter_update_s { uint64_t timestamp; };\n");
}

/// A host program that checks a flight-stack object against the reference step run with the
/// exported values directly: `object_steps` declares `obj` and defines STEP(c, y1, y2, h) and
/// CORRECTOR(c) / OBSERVER(c) for its states.
std::string check_program(const std::vector<ParamRow>& rows, const std::string& prologue,
                          const std::string& object) {
  std::string v = "static const float v[] = {";
  for (const ParamRow& p : rows) v += p.value + ", ";
  v += "};\n";
  return prologue + v + R"(#include <math.h>
#include <stdio.h>
int main() {
)" + object +
         R"(
  for (int c = 0; c < 6; ++c) {
    const int b = 2 + 8 * c;
    deco_corrector_params_t p;
    deco_observer_params_t q;
    deco_corrector_init(&p, v[b], v[b + 1], v[b + 2], v[b + 3], v[0], (uint8_t)v[1]);
    deco_observer_init(&q, v[b + 4], v[b + 5], v[b + 6], v[b + 7], (uint8_t)v[1]);
    deco_corrector_state_t s = {0, 0, 0};
    deco_observer_state_t o = {0, 0, 0};
    for (int k = 0; k < 300; ++k) {
      const float t = 0.01f * (float)k;
      const float y1 = (float)(c + 1) * sinf(t) + (k > 100 ? 0.5f : 0.f);
      const float y2 = (float)(c + 1) * cosf(t);
      const float h = 0.1f * (float)c;
      STEP(c, y1, y2, h);
      deco_corrector_step(&p, &s, y1, y2, v[0]);
      deco_observer_step(&q, &o, y2, h, v[0]);
      if (s.x1 != CORRECTOR(c).x1 || s.x2 != CORRECTOR(c).x2 || o.x3 != OBSERVER(c).x3 ||
          o.x4 != OBSERVER(c).x4) {
        printf("channel %d step %d: %g %g %g %g against %g %g %g %g\n", c, k, (double)CORRECTOR(c).x1,
               (double)CORRECTOR(c).x2, (double)OBSERVER(c).x3, (double)OBSERVER(c).x4, (double)s.x1,
               (double)s.x2, (double)o.x3, (double)o.x4);
        return 3;
      }
    }
    if (!(fabsf(s.x1) > 0.1f && fabsf(s.x2) > 0.1f)) {
      printf("channel %d did not move\n", c);
      return 4;
    }
  }
  printf("ok\n");
  return 0;
}
)";
}

TEST(ExportPx4Module, CompilesAgainstPx4StubsAndStepsWithTheParametersItReads) {
  if (!have("gcc") || !have("g++")) GTEST_SKIP() << "gcc or g++ not found";
  TempDir dir;
  const std::vector<ParamRow> rows = paper_params(dir);
  const auto r =
      run_cli({"export", "--format", "px4-module", "--out", (dir.path() / "m").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> names;
  for (const ParamRow& p : rows) names.push_back(p.name);
  write_px4_stubs(dir, names);
  // The module's parameter values in the stub are module.yaml's defaults, in its order.
  const YAML::Node defs =
      YAML::LoadFile((dir.path() / "m" / "module.yaml").string())["parameters"][0]["definitions"];
  std::string values = "float g_stub_params[] = {";
  for (const auto& kv : defs) values += kv.second["default"].as<std::string>() + ", ";
  values += "};\n";
  dir.write(
      "main.cpp",
      check_program(rows, values + "#include \"m/decotune_module.cpp\"\n",
                    "  Decotune obj;\n  if (!obj.init() || obj.interval_us != 10000) return 2;\n"
                    "#define STEP(c, y1, y2, h) obj.step(c, y1, y2, h, v[0])\n"
                    "#define CORRECTOR(c) obj.corrector_state(c)\n"
                    "#define OBSERVER(c) obj.observer_state(c)\n"));
  EXPECT_TRUE(
      run_in(dir.path(),
             "gcc -std=c99 -Wall -Wextra -Werror -pedantic -c m/decotune_estimators.c -o "
             "est.o && g++ -std=gnu++17 -Wall -Wextra -Werror -Wno-unused-parameter "
             "-DMODULE_NAME='\"decotune\"' -Istubs -Im main.cpp est.o -lm -o px4 && ./px4"));
  EXPECT_EQ(read_all(dir.path() / "log.txt"), "ok\n");
}

void write_ardupilot_stubs(const TempDir& dir) {
  fs::create_directories(dir.path() / "stubs/AP_Param");
  dir.write("stubs/AP_Param/AP_Param.h", R"(#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
template <typename T> class AP_ParamT {
 public:
  const T& get() const { return _value; }
  void set(const T& v) { _value = v; }
 private:
  T _value{};
};
using AP_Float = AP_ParamT<float>;
using AP_Int8 = AP_ParamT<int8_t>;
class AP_Param {
 public:
  struct GroupInfo { const char* name; uint8_t idx; size_t offset; size_t size; float def_value; };
  static void setup_object_defaults(void* object, const GroupInfo* info) {
    for (; info->idx != 0xFF; ++info) {
      char* at = static_cast<char*>(object) + info->offset;
      if (info->size == sizeof(AP_Float)) {
        reinterpret_cast<AP_Float*>(at)->set(info->def_value);
      } else {
        reinterpret_cast<AP_Int8*>(at)->set((int8_t)info->def_value);
      }
    }
  }
};
#define AP_GROUPINFO(name, idx, clazz, element, def) \
  { name, idx, offsetof(clazz, element), sizeof(((clazz*)nullptr)->element), (float)(def) }
#define AP_GROUPEND { "", 0xFF, 0, 0, 0.0f }
)");
}

TEST(ExportArduPilotLibrary, VarInfoDeclaresTheParamFileParametersWithTheirDocs) {
  TempDir dir;
  const fs::path lib = dir.path() / "AP_Decotune";
  auto r = run_cli({"export", "--format", "ardupilot-library", "--out", lib.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(files_in(lib),
            (std::vector<std::string>{"AP_Decotune.cpp", "AP_Decotune.h", "decotune_estimators.cpp",
                                      "decotune_estimators.h"}));
  const fs::path param = dir.path() / "decotune.param";
  r = run_cli({"export", "--format", "ardupilot-param", "--out", param.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::pair<std::string, std::string>> expected;
  for (const std::string& l : lines_of(read_all(param))) {
    if (l.empty() || l[0] == '#') continue;
    const auto comma = l.find(',');
    expected.emplace_back(l.substr(0, comma), l.substr(comma + 1));
  }
  ASSERT_EQ(expected.size(), 50u);
  // Each entry: its @Param block, then AP_GROUPINFO("NAME", idx, AP_Decotune, _member, default).
  const std::string cpp = read_all(lib / "AP_Decotune.cpp");
  const std::regex entry(
      R"re(    // @Param: ([A-Z0-9_]+)\n    // @DisplayName: [^\n]+\n    // @Description: [^\n]+\n    // (@Range: [0-9.e+-]+ [0-9.e+-]+|@Values: 0:Forward Euler,1:RK4,2:Semi-implicit)\n(    // @Units: s\n)?    // @User: Advanced\n    AP_GROUPINFO\("([A-Z0-9_]+)", ([0-9]+), AP_Decotune, _[a-z0-9_]+, ([^)]+)\),)re");
  std::size_t i = 0;
  for (auto it = std::sregex_iterator(cpp.begin(), cpp.end(), entry); it != std::sregex_iterator();
       ++it, ++i) {
    const std::smatch& m = *it;
    ASSERT_LT(i, expected.size());
    SCOPED_TRACE(m[1].str());
    EXPECT_EQ(m[1], m[4]);  // @Param names the entry
    const std::string full = "DECO_" + m[4].str();
    EXPECT_EQ(full, expected[i].first);
    EXPECT_LE(full.size(), 16u);  // ArduPilot's limit, the group prefix included
    EXPECT_EQ(std::stoi(m[5]), static_cast<int>(i) + 1);  // indices 1..50 of the 63
    EXPECT_EQ(as_float(m[6]), as_float(expected[i].second));
    EXPECT_EQ(m[3].matched, full == "DECO_TS");
  }
  EXPECT_EQ(i, expected.size());
}

TEST(ExportArduPilotLibrary, CompilesAgainstAnApParamStubAndStepsWithItsDefaults) {
  if (!have("g++")) GTEST_SKIP() << "g++ not found";
  TempDir dir;
  const std::vector<ParamRow> rows = paper_params(dir);
  const auto r =
      run_cli({"export", "--format", "ardupilot-library", "--out", (dir.path() / "lib").string()});
  ASSERT_EQ(r.code, 0) << r.err;
  write_ardupilot_stubs(dir);
  dir.write("main.cpp", check_program(rows, "#include \"AP_Decotune.h\"\n",
                                      "  AP_Decotune obj;\n"
                                      "  if (obj.sample_period_s() != v[0]) return 2;\n"
                                      "#define STEP(c, y1, y2, h) obj.step(c, y1, y2, h, v[0])\n"
                                      "#define CORRECTOR(c) obj.corrector_state(c)\n"
                                      "#define OBSERVER(c) obj.observer_state(c)\n"));
  EXPECT_TRUE(run_in(dir.path(),
                     "g++ -std=gnu++17 -Wall -Wextra -Werror -Wdouble-promotion -Istubs -Ilib "
                     "main.cpp lib/AP_Decotune.cpp lib/decotune_estimators.cpp -lm -o ap && ./ap"));
  EXPECT_EQ(read_all(dir.path() / "log.txt"), "ok\n");
}

TEST(ExportPx4Params, VehicleIdInEveryRow) {
  TempDir dir;
  const fs::path out = dir.path() / "v.params";
  const auto r =
      run_cli({"export", "--format", "px4-params", "--out", out.string(), "--vehicle-id", "42"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = read_all(out);
  EXPECT_EQ(params_rows(text, 42).size(), 50u);
  EXPECT_EQ(lines_of(text).front(),
            "# Onboard parameters for Vehicle 42, exported by decotune (docs/firmware.md)");
  // The library refuses what the command line refuses.
  const presets::Preset paper = presets::load_preset("paper");
  EXPECT_THROW(px4_params_text(paper.estimators, export_provenance(paper, "paper"), 0),
               std::invalid_argument);
  EXPECT_THROW(px4_params_text(paper.estimators, export_provenance(paper, "paper"), 256),
               std::invalid_argument);
  EXPECT_THROW(export_files(paper.estimators, export_provenance(paper, "paper"),
                            ExportFormat::kJson, "p.json", ExportOptions{7}),
               std::invalid_argument);
}

TEST(ExportFlightStacks, EveryParameterNameFitsSixteenCharacters) {
  const presets::Preset paper = presets::load_preset("paper");
  const std::vector<FlightParam> params = flight_params(paper.estimators);
  ASSERT_EQ(params.size(), 50u);
  std::size_t longest = 0;
  for (const FlightParam& p : params) {
    EXPECT_TRUE(p.name.starts_with(kArduPilotGroupPrefix)) << p.name;
    longest = std::max(longest, p.name.size());
  }
  EXPECT_EQ(longest, kMaxFlightParamName);  // DECO_PSI_ALPHA_C and the like: exactly 16
}

// ---------------------------------------------------------------------------------------------
// Numbers under a comma locale

/// The process in de_DE.UTF-8 (LC_NUMERIC: ',' as the decimal point) while alive: the system's
/// if installed, else one localedef builds into a temporary folder (LOCPATH). Restores the
/// locale and LOCPATH after.
class CommaLocale {
 public:
  CommaLocale() {
    previous_ = std::setlocale(LC_ALL, nullptr);
    if (const char* p = std::getenv("LOCPATH")) locpath_ = p;
    had_locpath_ = std::getenv("LOCPATH") != nullptr;
    if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8") == nullptr) {
      const std::string cmd = "localedef -i de_DE -f UTF-8 '" +
                              (dir_.path() / "de_DE.UTF-8").string() + "' > /dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) {
        ::setenv("LOCPATH", dir_.path().c_str(), 1);
        active_ = std::setlocale(LC_NUMERIC, "de_DE.UTF-8") != nullptr;
      }
    } else {
      active_ = true;
    }
  }
  ~CommaLocale() {
    std::setlocale(LC_ALL, previous_.c_str());
    if (had_locpath_) {
      ::setenv("LOCPATH", locpath_.c_str(), 1);
    } else {
      ::unsetenv("LOCPATH");
    }
  }
  CommaLocale(const CommaLocale&) = delete;
  CommaLocale& operator=(const CommaLocale&) = delete;
  [[nodiscard]] bool active() const { return active_; }

 private:
  TempDir dir_;
  std::string previous_;
  std::string locpath_;
  bool had_locpath_ = false;
  bool active_ = false;
};

TEST(ExportLocale, EveryFormatWritesDecimalPointsUnderACommaLocale) {
  TempDir dir;
  const presets::Preset paper = presets::load_preset("paper");
  const ExportProvenance provenance = export_provenance(paper, "paper");
  std::map<std::string, std::string> texts;
  {
    CommaLocale comma;
    if (!comma.active()) GTEST_SKIP() << "no de_DE.UTF-8 locale and localedef could not make one";
    char probe[16];
    std::snprintf(probe, sizeof probe, "%g", 0.5);
    ASSERT_EQ(std::string(probe), "0,5");  // the locale is in force for the C library
    char c_probe[16];
    c_snprintf(c_probe, sizeof c_probe, "%g", 0.5);
    EXPECT_EQ(std::string(c_probe), "0.5");
    EXPECT_EQ(format_g(0.00999999978, 9), "0.00999999978");
    // What the workbench's export dialog runs (export_set, its preview export_files).
    for (ExportFormat f : {ExportFormat::kCHeader, ExportFormat::kJson, ExportFormat::kPx4Params,
                           ExportFormat::kArduPilotParam, ExportFormat::kPx4Module,
                           ExportFormat::kArduPilotLibrary}) {
      const fs::path target =
          dir.path() / std::string(to_string(f)) / (writes_folder(f) ? "out" : "decotune_params.h");
      for (const fs::path& p : export_set(paper.estimators, provenance, f, target, false)) {
        texts[fs::relative(p, dir.path()).string()] = read_all(p);
      }
    }
  }
  ASSERT_EQ(texts.size(), 3u + 1u + 1u + 1u + 6u + 4u);
  const std::regex comma_number(R"([0-9],[0-9])");
  for (const auto& [path, text] : texts) {
    if (path.ends_with("decotune_estimators.c") || path.ends_with("decotune_estimators.cpp") ||
        path.ends_with("decotune_estimators.h")) {
      continue;  // C source, not numbers the export formats
    }
    SCOPED_TRACE(path);
    // No digit,digit anywhere but in the ArduPilot file's NAME,VALUE separators.
    for (const std::string& line : lines_of(text)) {
      if (path.starts_with("ardupilot-param/") && line.starts_with("DECO_")) continue;
      if (line.starts_with("    // @Values: ")) continue;  // "0:Forward Euler,1:RK4,..."
      EXPECT_FALSE(std::regex_search(line, comma_number)) << line;
    }
  }
  EXPECT_NE(
      texts["c-header/decotune_params.h"].find("#define DECO_SAMPLE_PERIOD_S 0.00999999978f\n"),
      std::string::npos);
  EXPECT_NE(texts["json/decotune_params.h"].find("\"sample_period_s\": 0.01"), std::string::npos);
  EXPECT_NE(texts["px4-params/decotune_params.h"].find("1\t1\tDECO_TS\t0.00999999978\t9\n"),
            std::string::npos);
  EXPECT_NE(texts["ardupilot-param/decotune_params.h"].find("\nDECO_X_ALPHA_C,0.100000001\n"),
            std::string::npos);
  EXPECT_NE(texts["px4-module/out/module.yaml"].find("default: 0.00999999978\n"),
            std::string::npos);
  EXPECT_NE(texts["ardupilot-library/out/AP_Decotune.cpp"].find(
                "AP_GROUPINFO(\"TS\", 1, AP_Decotune, _ts, 0.00999999978f)"),
            std::string::npos);
  // The locale is restored.
  char after[16];
  std::snprintf(after, sizeof after, "%g", 0.5);
  EXPECT_EQ(std::string(after), "0.5");
}

}  // namespace
}  // namespace decotune::cli
