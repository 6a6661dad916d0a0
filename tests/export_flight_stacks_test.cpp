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
  void stub_run() { Run(); }  // what the work queue does every interval_us
  uint32_t interval_us = 0;
 protected:
  virtual void Run() = 0;
};
}
)");
  // The clock: the test sets g_stub_now.
  fs::create_directories(dir.path() / "stubs/drivers");
  dir.write("stubs/drivers/drv_hrt.h", R"(#pragma once
#include <cstdint>
typedef uint64_t hrt_abstime;
inline hrt_abstime g_stub_now = 0;  // us since boot
inline hrt_abstime hrt_absolute_time() { return g_stub_now; }
namespace time_literals {
constexpr hrt_abstime operator""_s(unsigned long long s) { return s * 1000000ULL; }
constexpr hrt_abstime operator""_ms(unsigned long long ms) { return ms * 1000ULL; }
constexpr hrt_abstime operator""_us(unsigned long long us) { return us; }
}
)");
  // A bus of one message per topic: stub_publish stores its bytes, a Subscription copies them
  // when their generation is new to it (updated(), update(), copy() as uORB's).
  dir.write("stubs/uORB/Subscription.hpp", R"(#pragma once
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>
#define ORB_ID(name) (#name)
namespace uORB {
struct StubTopic { std::vector<unsigned char> data; unsigned generation = 0; };
inline std::map<std::string, StubTopic>& stub_topics() { static std::map<std::string, StubTopic> topics; return topics; }
template <class T> void stub_publish(const char* name, const T& message) {
  StubTopic& t = stub_topics()[name];
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(&message);
  t.data.assign(bytes, bytes + sizeof message);
  ++t.generation;
}
class Subscription {
 public:
  explicit Subscription(const char* topic, uint8_t instance = 0) : _topic(topic) { (void)instance; }
  bool updated() {
    const auto it = stub_topics().find(_topic);
    return it != stub_topics().end() && it->second.generation != _last_generation;
  }
  bool update(void* dst) { return updated() && copy(dst); }
  bool copy(void* dst) {
    const auto it = stub_topics().find(_topic);
    if (it == stub_topics().end() || it->second.data.empty()) return false;
    std::memcpy(dst, it->second.data.data(), it->second.data.size());
    _last_generation = it->second.generation;
    return true;
  }
 private:
  std::string _topic;
  unsigned _last_generation = 0;
};
}
)");
  dir.write("stubs/uORB/SubscriptionInterval.hpp", R"(#pragma once
#include <cstdint>
#include <drivers/drv_hrt.h>
#include <uORB/Subscription.hpp>
namespace uORB {
class SubscriptionInterval {
 public:
  SubscriptionInterval(const char*, uint64_t) {}
  bool updated() { return false; }
  template <class T> bool copy(T*) { return false; }
};
}
)");
  // PX4's MapProjection API with an equirectangular projection about the reference. PX4's is
  // azimuthal equidistant: at the test's fix, 1e-5 deg north and east of the reference, the two
  // differ by less than 2e-7 m.
  fs::create_directories(dir.path() / "stubs/lib/geo");
  dir.write("stubs/lib/geo/geo.h", R"(#pragma once
#include <cmath>
#include <cstdint>
static constexpr float CONSTANTS_ONE_G = 9.80665f;
static constexpr double CONSTANTS_RADIUS_OF_EARTH = 6371000;
class MapProjection final {
 public:
  MapProjection() = default;
  MapProjection(double lat_0, double lon_0, uint64_t timestamp = 0) { initReference(lat_0, lon_0, timestamp); }
  void initReference(double lat_0, double lon_0, uint64_t timestamp = 0) {
    _lat = lat_0;
    _lon = lon_0;
    _timestamp = timestamp;
    _init = true;
  }
  bool isInitialized() const { return _init; }
  uint64_t getProjectionReferenceTimestamp() const { return _timestamp; }
  void project(double lat, double lon, float& x, float& y) const {
    const double rad = 3.14159265358979323846 / 180.0;
    x = static_cast<float>((lat - _lat) * rad * CONSTANTS_RADIUS_OF_EARTH);
    y = static_cast<float>((lon - _lon) * rad * CONSTANTS_RADIUS_OF_EARTH * std::cos(_lat * rad));
  }
 private:
  double _lat = 0.0;
  double _lon = 0.0;
  uint64_t _timestamp = 0;
  bool _init = false;
};
)");
  dir.write(
      "stubs/uORB/topics/parameter_update.h",
      "#pragma once\n#include <cstdint>\nstruct parameter_update_s { uint64_t timestamp; };\n");
  // The fields the module reads, named and typed as in PX4's msg/*.msg.
  dir.write("stubs/uORB/topics/sensor_gps.h", R"(#pragma once
#include <cstdint>
struct sensor_gps_s {
  uint64_t timestamp;
  double latitude_deg;
  double longitude_deg;
  double altitude_msl_m;
  uint8_t fix_type;
  float vel_n_m_s;
  float vel_e_m_s;
  float vel_d_m_s;
  bool vel_ned_valid;
};
)");
  dir.write("stubs/uORB/topics/vehicle_local_position.h", R"(#pragma once
#include <cstdint>
struct vehicle_local_position_s {
  uint64_t timestamp;
  bool xy_global;
  bool z_global;
  uint64_t ref_timestamp;
  double ref_lat;
  double ref_lon;
  float ref_alt;
};
)");
  dir.write("stubs/uORB/topics/vehicle_attitude.h", R"(#pragma once
#include <cstdint>
struct vehicle_attitude_s { uint64_t timestamp; float q[4]; uint8_t quat_reset_counter; };
)");
  dir.write("stubs/uORB/topics/vehicle_angular_velocity.h", R"(#pragma once
#include <cstdint>
struct vehicle_angular_velocity_s { uint64_t timestamp; float xyz[3]; float xyz_derivative[3]; };
)");
  dir.write("stubs/uORB/topics/vehicle_acceleration.h", R"(#pragma once
#include <cstdint>
struct vehicle_acceleration_s { uint64_t timestamp; float xyz[3]; };
)");
}

/// How the module is compiled on the host: gnu++17 with the warnings PX4 builds with
/// (cmake/px4_add_common_flags.cmake), as errors.
const std::string kPx4CompileFlags =
    "-std=gnu++17 -Wall -Wextra -Werror -Warray-bounds -Wcast-align -Wdisabled-optimization "
    "-Wdouble-promotion -Wfloat-equal -Wformat-security -Winit-self -Wlogical-op "
    "-Wpointer-arith -Wshadow -Wuninitialized -Wunused-variable -Wunused-but-set-variable "
    "-Wreorder -Wno-missing-field-initializers -Wno-unused-parameter -fno-exceptions -fno-rtti "
    "-fno-threadsafe-statics -DMODULE_NAME='\"decotune\"'";

/// After the module's text: the test's own code compares floats exactly and passes them to
/// printf, which PX4's warnings (kPx4CompileFlags) would refuse.
const std::string kHarnessPragmas =
    "#pragma GCC diagnostic ignored \"-Wfloat-equal\"\n"
    "#pragma GCC diagnostic ignored \"-Wdouble-promotion\"\n";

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

/// Exports the paper's module to `dir`/m and writes the PX4 stubs beside it; returns the
/// .params file's rows and, in *values, the definition of g_stub_params: module.yaml's
/// defaults in its order, the values the module's parameters read in the stub.
std::vector<ParamRow> export_module_with_stubs(const TempDir& dir, std::string* values) {
  const std::vector<ParamRow> rows = paper_params(dir);
  const auto r =
      run_cli({"export", "--format", "px4-module", "--out", (dir.path() / "m").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<std::string> names;
  for (const ParamRow& p : rows) names.push_back(p.name);
  write_px4_stubs(dir, names);
  const YAML::Node defs =
      YAML::LoadFile((dir.path() / "m" / "module.yaml").string())["parameters"][0]["definitions"];
  *values = "float g_stub_params[] = {";
  for (const auto& kv : defs) *values += kv.second["default"].as<std::string>() + ", ";
  *values += "};\n";
  return rows;
}

/// Compiles the reference C step and `dir`/main.cpp (which includes the module) as PX4 would
/// and runs it, its output in `dir`/log.txt.
bool build_and_run_px4(const TempDir& dir) {
  return run_in(dir.path(),
                "gcc -std=c99 -Wall -Wextra -Werror -pedantic -c m/decotune_estimators.c -o "
                "est.o && g++ " +
                    kPx4CompileFlags + " -Istubs -Im main.cpp est.o -lm -o px4 && ./px4");
}

TEST(ExportPx4Module, CompilesAgainstPx4StubsAndStepsWithTheParametersItReads) {
  if (!have("gcc") || !have("g++")) GTEST_SKIP() << "gcc or g++ not found";
  TempDir dir;
  std::string values;
  const std::vector<ParamRow> rows = export_module_with_stubs(dir, &values);
  dir.write(
      "main.cpp",
      check_program(rows, values + "#include \"m/decotune_module.cpp\"\n" + kHarnessPragmas,
                    "  Decotune obj;\n  if (!obj.init() || obj.interval_us != 10000) return 2;\n"
                    "#define STEP(c, y1, y2, h) obj.step(c, y1, y2, h, v[0])\n"
                    "#define CORRECTOR(c) obj.corrector_state(c)\n"
                    "#define OBSERVER(c) obj.observer_state(c)\n"));
  EXPECT_TRUE(build_and_run_px4(dir));
  EXPECT_EQ(read_all(dir.path() / "log.txt"), "ok\n");
}

/// The vehicle on the stub bus and the checks of what Run() steps each channel with. Every
/// step of every channel is followed by the reference C step, started and stepped as the
/// module's counters say with the readings the module recorded (follow()), and must equal it
/// bit for bit; the readings are checked against the topics' values computed here by other
/// means (the rotation of the Euler angles, the inverse kinematic relation, a central
/// difference).
const char* const kRunProgram = R"(#include <math.h>
#include <stdio.h>

static int failures = 0;
#define CHECK(cond) ((cond) ? (void)0 : (void)(printf("line %d: %s\n", __LINE__, #cond), ++failures))
static void check_near(int line, const char* what, double got, double expected, double tol) {
  if (!(fabs(got - expected) <= tol)) {
    printf("line %d: %s = %.9g, expected %.9g\n", line, what, got, expected);
    ++failures;
  }
}
#define CHECK_NEAR(got, expected, tol) check_near(__LINE__, #got, (got), (expected), (tol))

struct Reference {
  deco_corrector_params_t p;
  deco_observer_params_t q;
  deco_corrector_state_t s;
  deco_observer_state_t o;
  uint32_t steps, starts;
};
static Reference ref[6];

static void follow(const Decotune& m) {
  for (int c = 0; c < 6; ++c) {
    Reference& r = ref[c];
    const Decotune::Input& in = m.input(c);
    CHECK(in.valid == (m.steps(c) != r.steps));
    if (m.steps(c) == r.steps) continue;
    CHECK(m.steps(c) == r.steps + 1);
    if (m.starts(c) != r.starts) {
      CHECK(m.starts(c) == r.starts + 1);
      r.s.x1 = in.y1;
      r.s.x2 = in.y2;
      r.o.x3 = in.y2;
      r.o.x4 = 0.f;
      r.starts = m.starts(c);
    }
    deco_corrector_step(&r.p, &r.s, in.y1, in.y2, v[0]);
    deco_observer_step(&r.q, &r.o, in.y2, in.h, v[0]);
    r.steps = m.steps(c);
    const deco_corrector_state_t& s = m.corrector_state(c);
    const deco_observer_state_t& o = m.observer_state(c);
    if (!(s.x1 == r.s.x1 && s.x2 == r.s.x2 && o.x3 == r.o.x3 && o.x4 == r.o.x4)) {
      printf("channel %d step %u: %g %g %g %g against %g %g %g %g\n", c, (unsigned)r.steps,
             s.x1, s.x2, o.x3, o.x4, r.s.x1, r.s.x2, r.o.x3, r.o.x4);
      ++failures;
    }
    CHECK(s.flags == 0 && o.flags == 0);
  }
}

static const double kPi = 3.14159265358979323846;
static const double kRad = kPi / 180.0;
static const double kLat0 = 47.3977419, kLon0 = 8.5455938;
static const float kAlt0 = 488.0f;

/* e = (psi, theta, phi): body (FRD) -> NED, R = Rz(psi) Ry(theta) Rx(phi). */
static void rotation_of(const double e[3], double r[3][3]) {
  const double cy = cos(e[0]), sy = sin(e[0]), cp = cos(e[1]), sp = sin(e[1]), cr = cos(e[2]),
               sr = sin(e[2]);
  const double z[3][3] = {{cy, -sy, 0}, {sy, cy, 0}, {0, 0, 1}};
  const double y[3][3] = {{cp, 0, sp}, {0, 1, 0}, {-sp, 0, cp}};
  const double x[3][3] = {{1, 0, 0}, {0, cr, -sr}, {0, sr, cr}};
  double zy[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      zy[i][j] = 0;
      for (int k = 0; k < 3; ++k) zy[i][j] += z[i][k] * y[k][j];
    }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      r[i][j] = 0;
      for (int k = 0; k < 3; ++k) r[i][j] += zy[i][k] * x[k][j];
    }
}

static void quaternion_of(const double e[3], float q[4]) {
  const double cy = cos(e[0] / 2), sy = sin(e[0] / 2), cp = cos(e[1] / 2), sp = sin(e[1] / 2),
               cr = cos(e[2] / 2), sr = sin(e[2] / 2);
  q[0] = (float)(cr * cp * cy + sr * sp * sy);
  q[1] = (float)(sr * cp * cy - cr * sp * sy);
  q[2] = (float)(cr * sp * cy + sr * cp * sy);
  q[3] = (float)(cr * cp * sy - sr * sp * cy);
}

/* The body rates of Euler angle rates de at angles e (the inverse kinematic relation). */
static void body_rates(const double e[3], const double de[3], double w[3]) {
  w[0] = de[2] - de[0] * sin(e[1]);
  w[1] = de[1] * cos(e[2]) + de[0] * cos(e[1]) * sin(e[2]);
  w[2] = -de[1] * sin(e[2]) + de[0] * cos(e[1]) * cos(e[2]);
}

/* The attitude, rates and acceleration of a vehicle at Euler angles e with rates de and second
 * derivatives dde, accelerating at acc (NED, m/s^2), stamped t. */
static void publish_imu(hrt_abstime t, const double e[3], const double de[3], const double dde[3],
                        const double acc[3], uint8_t reset_counter = 0) {
  vehicle_attitude_s att{};
  att.timestamp = t;
  quaternion_of(e, att.q);
  att.quat_reset_counter = reset_counter;
  vehicle_angular_velocity_s av{};
  av.timestamp = t;
  double w[3], ep[3], em[3], dep[3], dem[3], wp[3], wm[3];
  body_rates(e, de, w);
  const double h = 1e-4;  // the rates' derivative: a central difference along e + de t + dde t^2/2
  for (int i = 0; i < 3; ++i) {
    ep[i] = e[i] + de[i] * h + 0.5 * dde[i] * h * h;
    em[i] = e[i] - de[i] * h + 0.5 * dde[i] * h * h;
    dep[i] = de[i] + dde[i] * h;
    dem[i] = de[i] - dde[i] * h;
  }
  body_rates(ep, dep, wp);
  body_rates(em, dem, wm);
  for (int i = 0; i < 3; ++i) {
    av.xyz[i] = (float)w[i];
    av.xyz_derivative[i] = (float)((wp[i] - wm[i]) / (2 * h));
  }
  vehicle_acceleration_s ac{};  // the specific force an accelerometer reads: R^T (acc - g)
  ac.timestamp = t;
  double r[3][3];
  rotation_of(e, r);
  const double f[3] = {acc[0], acc[1], acc[2] - 9.80665};
  for (int i = 0; i < 3; ++i) ac.xyz[i] = (float)(r[0][i] * f[0] + r[1][i] * f[1] + r[2][i] * f[2]);
  uORB::stub_publish("vehicle_attitude", att);
  uORB::stub_publish("vehicle_angular_velocity", av);
  uORB::stub_publish("vehicle_acceleration", ac);
}

/* A 3-D fix 1e-5 deg north and east of the reference and 2 m above it, with its velocity. */
static sensor_gps_s fix(hrt_abstime t) {
  sensor_gps_s g{};
  g.timestamp = t;
  g.latitude_deg = kLat0 + 1e-5;
  g.longitude_deg = kLon0 + 1e-5;
  g.altitude_msl_m = (double)kAlt0 + 2.0;
  g.fix_type = 3;
  g.vel_n_m_s = 1.5f;
  g.vel_e_m_s = -0.5f;
  g.vel_d_m_s = 0.25f;
  g.vel_ned_valid = true;
  return g;
}

static vehicle_local_position_s origin(double lat, double lon, uint64_t ref_timestamp) {
  vehicle_local_position_s lp{};
  lp.timestamp = ref_timestamp;
  lp.xy_global = true;
  lp.z_global = true;
  lp.ref_timestamp = ref_timestamp;
  lp.ref_lat = lat;
  lp.ref_lon = lon;
  lp.ref_alt = kAlt0;
  return lp;
}

int main() {
  for (int c = 0; c < 6; ++c) {
    const int b = 2 + 8 * c;
    deco_corrector_init(&ref[c].p, v[b], v[b + 1], v[b + 2], v[b + 3], v[0], (uint8_t)v[1]);
    deco_observer_init(&ref[c].q, v[b + 4], v[b + 5], v[b + 6], v[b + 7], (uint8_t)v[1]);
  }
  Decotune m;
  if (!m.init()) return 2;
  const double e[3] = {0.3, -0.2, 0.1}, de[3] = {0.05, -0.1, 0.2}, dde[3] = {0.3, 0.2, -0.1};
  const double acc[3] = {0.4, -0.3, 0.2};
  const double north = 1e-5 * kRad * 6371000.0;  // the stub projection's numbers
  const double east = 1e-5 * kRad * 6371000.0 * cos(kLat0 * kRad);
  const hrt_abstime t0 = 10000000;  // 10 s after boot

  // Every channel steps, started from its reading: y1, y2, h as published.
  g_stub_now = t0;
  uORB::stub_publish("vehicle_local_position", origin(kLat0, kLon0, 5000000));
  uORB::stub_publish("vehicle_gps_position", fix(t0));
  publish_imu(t0, e, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 6; ++c) CHECK(m.steps(c) == 1 && m.starts(c) == 1);
  CHECK_NEAR(m.input(0).y1, north, 1e-5);
  CHECK_NEAR(m.input(1).y1, east, 1e-5);
  CHECK_NEAR(m.input(2).y1, -2.0, 1e-5);
  CHECK_NEAR(m.input(0).y2, 1.5, 0.0);
  CHECK_NEAR(m.input(1).y2, -0.5, 0.0);
  CHECK_NEAR(m.input(2).y2, 0.25, 0.0);
  for (int i = 0; i < 3; ++i) {
    CHECK_NEAR(m.input(i).h, acc[i], 1e-5);
    CHECK_NEAR(m.input(3 + i).y1, e[i], 1e-6);  // psi, theta, phi of the quaternion
    CHECK_NEAR(m.input(3 + i).y2, de[i], 1e-6);
    CHECK_NEAR(m.input(3 + i).h, dde[i], 1e-5);
  }

  // 100 ms on, no new fix: the fix is held (zero-order hold) and the channels keep running.
  const Decotune::Input held = m.input(0);
  g_stub_now = t0 + 100000;
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 6; ++c) CHECK(m.steps(c) == 2 && m.starts(c) == 1);
  CHECK(m.input(0).y1 == held.y1 && m.input(0).y2 == held.y2);

  // A fix 500 ms old still counts; 501 ms old it does not: x, y, z wait, the attitude steps.
  g_stub_now = t0 + 500000;
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  CHECK(m.steps(0) == 3);
  g_stub_now = t0 + 501000;
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 3; ++c) CHECK(!m.input(c).valid && m.steps(c) == 3);
  for (int c = 3; c < 6; ++c) CHECK(m.input(c).valid && m.steps(c) == 4);

  // A fresh 2-D fix, and a 3-D fix without a valid velocity: no position step.
  sensor_gps_s g = fix(g_stub_now);
  g.fix_type = 2;
  uORB::stub_publish("vehicle_gps_position", g);
  m.stub_run();
  follow(m);
  g = fix(g_stub_now);
  g.vel_ned_valid = false;
  uORB::stub_publish("vehicle_gps_position", g);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 3; ++c) CHECK(!m.input(c).valid && m.steps(c) == 3);

  // A valid fix again: x, y, z start again from it.
  g_stub_now += 10000;
  uORB::stub_publish("vehicle_gps_position", fix(g_stub_now));
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 3; ++c) CHECK(m.steps(c) == 4 && m.starts(c) == 2);
  CHECK_NEAR(m.input(0).y1, north, 1e-5);

  // No global horizontal reference: x, y wait, z steps.
  vehicle_local_position_s lp = origin(kLat0, kLon0, 5000000);
  lp.xy_global = false;
  uORB::stub_publish("vehicle_local_position", lp);
  g_stub_now += 10000;
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  CHECK(!m.input(0).valid && !m.input(1).valid && m.input(2).valid);

  // The reference point moves 1e-5 deg north: x, y, z start again about it, the fix now on
  // its parallel.
  uORB::stub_publish("vehicle_local_position", origin(kLat0 + 1e-5, kLon0, 6000000));
  g_stub_now += 10000;
  publish_imu(g_stub_now, e, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 3; ++c) CHECK(m.input(c).valid && m.starts(c) == 3);
  CHECK_NEAR(m.input(0).y1, 0.0, 1e-5);
  CHECK_NEAR(m.input(1).y1, 1e-5 * kRad * 6371000.0 * cos((kLat0 + 1e-5) * kRad), 1e-5);

  // The attitude and acceleration 101 ms old: nothing steps (h of x, y, z needs them too).
  g_stub_now += 101000;
  uORB::stub_publish("vehicle_gps_position", fix(g_stub_now));
  m.stub_run();
  follow(m);
  for (int c = 0; c < 6; ++c) CHECK(!m.input(c).valid);

  // Pitched beyond 84.3 deg: psi, theta, phi wait; x, y, z step.
  const double steep[3] = {0.3, 1.5, 0.1};
  g_stub_now += 10000;
  publish_imu(g_stub_now, steep, de, dde, acc);
  m.stub_run();
  follow(m);
  for (int c = 0; c < 6; ++c) CHECK(m.input(c).valid == (c < 3));
  for (int c = 0; c < 3; ++c) CHECK_NEAR(m.input(c).h, acc[c], 1e-5);

  // Yaw across +-pi: read on from the last reading, without a 2 pi jump.
  double turn[3] = {kPi - 0.01, -0.2, 0.1};
  g_stub_now += 10000;
  publish_imu(g_stub_now, turn, de, dde, acc);
  m.stub_run();
  follow(m);
  CHECK_NEAR(m.input(3).y1, kPi - 0.01, 1e-5);
  const uint32_t starts = m.starts(3);
  turn[0] = -kPi + 0.01;
  g_stub_now += 10000;
  publish_imu(g_stub_now, turn, de, dde, acc);
  m.stub_run();
  follow(m);
  CHECK_NEAR(m.input(3).y1, kPi + 0.01, 1e-5);
  CHECK(m.starts(3) == starts);

  // An attitude reset: psi, theta, phi start again, yaw read as it is.
  g_stub_now += 10000;
  publish_imu(g_stub_now, turn, de, dde, acc, 1);
  m.stub_run();
  follow(m);
  for (int c = 3; c < 6; ++c) CHECK(m.starts(c) == starts + 1);
  CHECK_NEAR(m.input(3).y1, -kPi + 0.01, 1e-5);

  m.print_status();
  if (failures != 0) return 1;
  printf("ok\n");
  return 0;
}
)";

TEST(ExportPx4Module, RunStepsWithTheVehiclesTopicsOnlyWhenValidAndFresh) {
  if (!have("gcc") || !have("g++")) GTEST_SKIP() << "gcc or g++ not found";
  TempDir dir;
  std::string values;
  const std::vector<ParamRow> rows = export_module_with_stubs(dir, &values);
  std::string v = "static const float v[] = {";
  for (const ParamRow& p : rows) v += p.value + ", ";
  v += "};\n";
  dir.write("main.cpp",
            values + "#include \"m/decotune_module.cpp\"\n" + kHarnessPragmas + v + kRunProgram);
  EXPECT_TRUE(build_and_run_px4(dir));
  const std::string log = read_all(dir.path() / "log.txt");
  EXPECT_TRUE(log.ends_with("ok\n")) << log;
  // decotune status: one line per channel, all stepping at the end.
  for (const char* line :
       {"x     steps: y1 ", "z     steps: y1 ", "psi   steps: y1 ", "phi   steps: y1 "}) {
    EXPECT_NE(log.find(line), std::string::npos) << line << "\n" << log;
  }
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
