// The PX4 module and the ArduPilot library of `decotune export --format px4-module` and
// `--format ardupilot-library` (docs/firmware.md section 3): the DECO_* parameters of the
// .params / .param files declared where each flight stack looks for them, read into the
// reference implementation's params structs, and the reference step called with them.
#include <algorithm>
#include <charconv>
#include <locale>
#include <sstream>
#include <string>
#include <vector>

#include "decotune/engine/number_format.hpp"
#include "export.hpp"

namespace decotune::cli {

namespace {

/// The value rounded to float, shortest form that reads back as the same float, C locale.
std::string number(double v) { return format_g(static_cast<double>(static_cast<float>(v)), 9); }

/// A bound: the shortest text that reads back as the same float ("1e-06", "0.999999").
std::string bound(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, static_cast<float>(v));
  return std::string(buffer, r.ptr);
}

std::ostringstream classic_stream() {
  std::ostringstream o;
  o.imbue(std::locale::classic());
  return o;
}

/// A YAML double-quoted scalar.
std::string yaml_quoted(const std::string& text) {
  std::string s = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') s += '\\';
    s += c;
  }
  return s + "\"";
}

/// The parameter's name in the C++ member ("DECO_X_ALPHA_C" -> "x_alpha_c").
std::string member_name(const std::string& name) {
  std::string s = name.substr(kArduPilotGroupPrefix.size());
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

/// The 8 parameters of each channel follow DECO_TS and DECO_SCHEME in flight_params' order:
/// K1, K2, ALPHA_C, EPS_C, K3, K4, ALPHA_O, EPS_O.
constexpr std::size_t kChannelParams = 8;
constexpr std::size_t kFirstChannelParam = 2;

void provenance_comment(std::ostream& o, const ExportProvenance& p, const char* prefix) {
  o << prefix << "decotune " << sanitise_comment(p.version) << "; preset "
    << sanitise_comment(p.preset_name) << " (from " << sanitise_comment(p.preset_source)
    << ", content hash FNV-1a 64 " << p.preset_hash << ")\n";
  failed_rules_lines(o, p, prefix);
}

}  // namespace

std::string px4_module_yaml_text(const EstimatorSet& set, const ExportProvenance& provenance) {
  std::ostringstream o = classic_stream();
  o << "# PX4 module configuration exported by decotune (docs/firmware.md): the DECO_* parameters\n"
       "# of the .params file, defaults = the exported values.\n";
  provenance_comment(o, provenance, "# ");
  o << "module_name: decotune\n"
       "parameters:\n"
       "  - group: decotune\n"
       "    definitions:\n";
  for (const FlightParam& p : flight_params(set)) {
    o << "      " << p.name << ":\n";
    o << "        description:\n";
    o << "          short: " << yaml_quoted(p.display_name) << '\n';
    o << "          long: " << yaml_quoted(p.description) << '\n';
    if (p.integer) {
      o << "        type: enum\n"
           "        values:\n"
           "          0: Forward Euler\n"
           "          1: RK4\n"
           "          2: Semi-implicit\n";
      o << "        default: " << static_cast<int>(p.value) << '\n';
      o << "        min: " << static_cast<int>(p.min) << '\n';
      if (p.max) o << "        max: " << static_cast<int>(*p.max) << '\n';
    } else {
      o << "        type: float\n";
      o << "        default: " << number(p.value) << '\n';
      o << "        min: " << bound(p.min) << '\n';
      if (p.max) o << "        max: " << bound(*p.max) << '\n';
      if (!p.unit.empty()) o << "        unit: " << p.unit << '\n';
      o << "        decimal: 6\n";
    }
  }
  return o.str();
}

std::string px4_module_cmake_text() {
  return "# The decotune estimators as a PX4 module (exported by decotune, docs/firmware.md).\n"
         "px4_add_module(\n"
         "\tMODULE modules__decotune\n"
         "\tMAIN decotune\n"
         "\tSRCS\n"
         "\t\tdecotune_module.cpp\n"
         "\t\tdecotune_estimators.c\n"
         "\tMODULE_CONFIG\n"
         "\t\tmodule.yaml\n"
         "\tDEPENDS\n"
         "\t\tpx4_work_queue\n"
         ")\n";
}

std::string px4_module_kconfig_text() {
  return "menuconfig MODULES_DECOTUNE\n"
         "\tbool \"decotune\"\n"
         "\tdefault n\n"
         "\t---help---\n"
         "\t\tThe signal corrector and uncertainty observer exported by decotune\n";
}

std::string px4_module_cpp_text(const EstimatorSet& set, const ExportProvenance& provenance) {
  const std::vector<FlightParam> params = flight_params(set);
  std::ostringstream o = classic_stream();
  o << "/* decotune_module.cpp: the decotune estimators as a PX4 module (docs/firmware.md).\n";
  provenance_comment(o, provenance, " * ");
  o << R"( *
 * Reads the DECO_* parameters of module.yaml (ModuleParams), fills the params structs of
 * decotune_estimators.h with deco_corrector_init / deco_observer_init when they change, and
 * steps the six channels' correctors and observers every DECO_TS on a work queue.
 * read_channel() is where the vehicle's measurements come in: it returns false (no step)
 * until it is connected to the vehicle's topics.
 */
#include <px4_platform_common/module.h>
#include <px4_platform_common/module_params.h>
#include <px4_platform_common/px4_work_queue/ScheduledWorkItem.hpp>
#include <uORB/SubscriptionInterval.hpp>
#include <uORB/topics/parameter_update.h>

#include "decotune_estimators.h"

using namespace time_literals;

class Decotune : public ModuleBase<Decotune>, public ModuleParams, public px4::ScheduledWorkItem
{
public:
	static constexpr int kChannels = 6; /* x, y, z, psi, theta, phi */

	Decotune() : ModuleParams(nullptr), ScheduledWorkItem(MODULE_NAME, px4::wq_configurations::lp_default) {}
	~Decotune() override = default;

	static int task_spawn(int argc, char *argv[]);
	static int custom_command(int argc, char *argv[]);
	static int print_usage(const char *reason = nullptr);

	bool init();
	int print_status() override;

	/* One sample of channel c (0 x ... 5 phi): y1 the position reading (m or rad), y2 the
	 * velocity reading, h the channel's known input (m/s^2), dt the step (s). */
	void step(int c, float y1, float y2, float h, float dt);

	const deco_corrector_state_t &corrector_state(int c) const { return _corrector_state[c]; }
	const deco_observer_state_t &observer_state(int c) const { return _observer_state[c]; }

private:
	void Run() override;
	void load_parameters();
	bool read_channel(int c, float *y1, float *y2, float *h);

	deco_corrector_params_t _corrector[kChannels] {};
	deco_observer_params_t _observer[kChannels] {};
	deco_corrector_state_t _corrector_state[kChannels] {};
	deco_observer_state_t _observer_state[kChannels] {};
	float _ts{0.01f};

	uORB::SubscriptionInterval _parameter_update_sub{ORB_ID(parameter_update), 1_s};

	DEFINE_PARAMETERS(
)";
  for (std::size_t i = 0; i < params.size(); ++i) {
    const FlightParam& p = params[i];
    o << "\t\t(" << (p.integer ? "ParamInt" : "ParamFloat") << "<px4::params::" << p.name
      << ">) _param_" << member_name(p.name) << (i + 1 < params.size() ? "," : "") << '\n';
  }
  o << "\t)\n};\n\n";
  o << R"(void Decotune::load_parameters()
{
	_ts = _param_ts.get();
	const int32_t scheme = _param_scheme.get();
	const uint8_t s = (scheme >= 0 && scheme <= 2) ? (uint8_t)scheme : (uint8_t)DECO_SEMI_IMPLICIT;
)";
  for (std::size_t c = 0; c < kAllChannels.size(); ++c) {
    const std::size_t first = kFirstChannelParam + c * kChannelParams;
    auto m = [&](std::size_t k) {
      return "_param_" + member_name(params[first + k].name) + ".get()";
    };
    o << "\tdeco_corrector_init(&_corrector[" << c << "], " << m(0) << ", " << m(1) << ", " << m(2)
      << ", " << m(3) << ", _ts, s);\n";
    o << "\tdeco_observer_init(&_observer[" << c << "], " << m(4) << ", " << m(5) << ", " << m(6)
      << ", " << m(7) << ", s);\n";
  }
  o << R"(}

bool Decotune::init()
{
	load_parameters();
	if (!(_ts > 0.f)) {
		PX4_ERR("DECO_TS: expected a period > 0 s");
		return false;
	}
	ScheduleOnInterval((uint32_t)(_ts * 1e6f + 0.5f)); /* us, rounded */
	return true;
}

void Decotune::step(int c, float y1, float y2, float h, float dt)
{
	if (c < 0 || c >= kChannels) {
		return;
	}
	deco_corrector_step(&_corrector[c], &_corrector_state[c], y1, y2, dt);
	deco_observer_step(&_observer[c], &_observer_state[c], y2, h, dt);
}

bool Decotune::read_channel(int c, float *y1, float *y2, float *h)
{
	/* Connect the vehicle's measurements here (e.g. vehicle_local_position for x, y, z and
	 * vehicle_attitude / vehicle_angular_velocity for psi, theta, phi). */
	(void)c;
	(void)y1;
	(void)y2;
	(void)h;
	return false;
}

void Decotune::Run()
{
	if (should_exit()) {
		ScheduleClear();
		exit_and_cleanup();
		return;
	}

	if (_parameter_update_sub.updated()) {
		parameter_update_s update{};
		_parameter_update_sub.copy(&update);
		updateParams();
		load_parameters();
		ScheduleOnInterval((uint32_t)(_ts * 1e6f + 0.5f)); /* us, rounded */
	}

	for (int c = 0; c < kChannels; ++c) {
		float y1 = 0.f;
		float y2 = 0.f;
		float h = 0.f;
		if (read_channel(c, &y1, &y2, &h)) {
			step(c, y1, y2, h, _ts);
		}
	}
}

int Decotune::print_status()
{
	PX4_INFO("Ts %.4f s, scheme %d", (double)_ts, (int)_param_scheme.get());
	for (int c = 0; c < kChannels; ++c) {
		PX4_INFO("channel %d: xh1 %.4f xh2 %.4f xh4 %.4f flags %d", c, (double)_corrector_state[c].x1,
			 (double)_corrector_state[c].x2, (double)_observer_state[c].x4,
			 (int)(_corrector_state[c].flags | _observer_state[c].flags));
	}
	return 0;
}

int Decotune::task_spawn(int argc, char *argv[])
{
	(void)argc;
	(void)argv;
	Decotune *instance = new Decotune();
	if (instance) {
		_object.store(instance);
		_task_id = task_id_is_work_queue;
		if (instance->init()) {
			return PX4_OK;
		}
	} else {
		PX4_ERR("alloc failed");
	}
	delete instance;
	_object.store(nullptr);
	_task_id = -1;
	return PX4_ERROR;
}

int Decotune::custom_command(int argc, char *argv[])
{
	(void)argc;
	(void)argv;
	return print_usage("unknown command");
}

int Decotune::print_usage(const char *reason)
{
	if (reason) {
		PX4_WARN("%s\n", reason);
	}
	PRINT_MODULE_DESCRIPTION("The decotune signal corrector and uncertainty observer (docs/firmware.md).");
	PRINT_MODULE_USAGE_NAME("decotune", "estimator");
	PRINT_MODULE_USAGE_COMMAND("start");
	PRINT_MODULE_USAGE_DEFAULT_COMMANDS();
	return 0;
}

extern "C" __EXPORT int decotune_main(int argc, char *argv[])
{
	return Decotune::main(argc, argv);
}
)";
  return o.str();
}

std::string ardupilot_library_h_text(const EstimatorSet& set, const ExportProvenance& provenance) {
  const std::vector<FlightParam> params = flight_params(set);
  std::ostringstream o = classic_stream();
  o << "/* AP_Decotune.h: the decotune estimators as an ArduPilot library (docs/firmware.md).\n";
  provenance_comment(o, provenance, " * ");
  o << R"( *
 * Add an AP_Decotune to the vehicle's parameters as a group with the prefix "DECO_"
 * (AP_SUBGROUPINFO(decotune, "DECO_", <index>, ParametersG2, AP_Decotune)), call
 * update_parameters() when the parameters may have changed and step() every DECO_TS.
 */
#pragma once

#include <AP_Param/AP_Param.h>

#include "decotune_estimators.h"

class AP_Decotune {
public:
    static constexpr uint8_t num_channels = 6;  // x, y, z, psi, theta, phi

    AP_Decotune();

    /* Do not allow copies */
    AP_Decotune(const AP_Decotune &other) = delete;
    AP_Decotune &operator=(const AP_Decotune&) = delete;

    static const struct AP_Param::GroupInfo var_info[];

    // fill the estimators' params structs from the parameters (derived constants included)
    void update_parameters();

    // one sample of channel c (0 x ... 5 phi): y1 position (m or rad), y2 velocity, h the
    // channel's known input (m/s^2), dt the step (s)
    void step(uint8_t c, float y1, float y2, float h, float dt);

    float sample_period_s() const { return _ts.get(); }
    const deco_corrector_state_t &corrector_state(uint8_t c) const { return _corrector_state[c < num_channels ? c : 0]; }
    const deco_observer_state_t &observer_state(uint8_t c) const { return _observer_state[c < num_channels ? c : 0]; }

private:
)";
  for (const FlightParam& p : params) {
    o << "    " << (p.integer ? "AP_Int8" : "AP_Float") << " _" << member_name(p.name) << ";\n";
  }
  o << R"(
    deco_corrector_params_t _corrector[num_channels] {};
    deco_observer_params_t _observer[num_channels] {};
    deco_corrector_state_t _corrector_state[num_channels] {};
    deco_observer_state_t _observer_state[num_channels] {};
};
)";
  return o.str();
}

std::string ardupilot_library_cpp_text(const EstimatorSet& set,
                                       const ExportProvenance& provenance) {
  const std::vector<FlightParam> params = flight_params(set);
  std::ostringstream o = classic_stream();
  o << "/* AP_Decotune.cpp: the DECO_* parameters of the decotune estimators (docs/firmware.md).\n";
  provenance_comment(o, provenance, " * ");
  o << " */\n#include \"AP_Decotune.h\"\n\n"
       "const AP_Param::GroupInfo AP_Decotune::var_info[] = {\n";
  int index = 1;
  for (const FlightParam& p : params) {
    const std::string in_group = p.name.substr(kArduPilotGroupPrefix.size());
    o << "    // @Param: " << in_group << '\n';
    o << "    // @DisplayName: " << p.display_name << '\n';
    o << "    // @Description: " << p.description << '\n';
    if (p.integer) {
      o << "    // @Values: 0:Forward Euler,1:RK4,2:Semi-implicit\n";
    } else {
      // ArduPilot's @Range takes both ends; an unbounded one is documented up to 1 s for Ts
      // and 1e6 for a gain (or the exported value, if larger), as advice to the ground station.
      const double hi = p.max ? *p.max : std::max(p.unit == "s" ? 1.0 : 1e6, p.value);
      o << "    // @Range: " << bound(p.min) << ' ' << bound(hi) << '\n';
    }
    if (!p.unit.empty()) o << "    // @Units: " << p.unit << '\n';
    o << "    // @User: Advanced\n";
    o << "    AP_GROUPINFO(\"" << in_group << "\", " << index++ << ", AP_Decotune, _"
      << member_name(p.name) << ", "
      << (p.integer ? std::to_string(static_cast<int>(p.value)) : float_literal(p.value))
      << "),\n\n";
  }
  o << "    AP_GROUPEND\n};\n\n";
  o << R"(AP_Decotune::AP_Decotune()
{
    AP_Param::setup_object_defaults(this, var_info);
    update_parameters();
}

void AP_Decotune::update_parameters()
{
    const float ts = _ts.get();
    const int8_t scheme = _scheme.get();
    const uint8_t s = (scheme >= 0 && scheme <= 2) ? (uint8_t)scheme : (uint8_t)DECO_SEMI_IMPLICIT;
)";
  for (std::size_t c = 0; c < kAllChannels.size(); ++c) {
    const std::size_t first = kFirstChannelParam + c * kChannelParams;
    auto m = [&](std::size_t k) {
      std::string call(1, '_');  // (built up: gcc 12 warns falsely on "_" + std::string)
      call += member_name(params[first + k].name);
      call += ".get()";
      return call;
    };
    o << "    deco_corrector_init(&_corrector[" << c << "], " << m(0) << ", " << m(1) << ", "
      << m(2) << ", " << m(3) << ", ts, s);\n";
    o << "    deco_observer_init(&_observer[" << c << "], " << m(4) << ", " << m(5) << ", " << m(6)
      << ", " << m(7) << ", s);\n";
  }
  o << R"(}

void AP_Decotune::step(uint8_t c, float y1, float y2, float h, float dt)
{
    if (c >= num_channels) {
        return;
    }
    deco_corrector_step(&_corrector[c], &_corrector_state[c], y1, y2, dt);
    deco_observer_step(&_observer[c], &_observer_state[c], y2, h, dt);
}
)";
  return o.str();
}

}  // namespace decotune::cli
