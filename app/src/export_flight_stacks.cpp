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
         "\t\tgeo\n"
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
 * every DECO_TS, on a work queue, steps the six channels' correctors and observers with the
 * vehicle's measurements (docs/firmware.md 3.1):
 *
 *   x, y, z (NED, m)       y1 the GPS fix (vehicle_gps_position) projected to north-east-down
 *                          about the EKF's reference point (vehicle_local_position ref_lat,
 *                          ref_lon, ref_alt) with MapProjection; y2 the GPS velocity
 *                          vel_n/e/d_m_s; h the measured acceleration in NED: the specific
 *                          force of vehicle_acceleration (FRD) rotated by vehicle_attitude.q,
 *                          plus gravity.
 *   psi, theta, phi (rad)  y1 the Euler angles (3-2-1: yaw, pitch, roll) of vehicle_attitude.q;
 *                          y2 the Euler angle rates of the body rates vehicle_angular_velocity.xyz
 *                          and h their derivatives, from xyz_derivative (the kinematic relation,
 *                          exact at every attitude away from theta = +-90 deg).
 *
 * A channel steps only with valid, fresh data: x, y, z with a 3-D fix whose velocity is valid,
 * at most kGpsTimeout old (the fix is held between the receiver's 5-10 Hz updates, a zero-order
 * hold), the reference point valid (xy_global for x, y; z_global for z), and an attitude and
 * acceleration at most kImuTimeout old; psi, theta, phi with an attitude and rates at most
 * kImuTimeout old and cos(theta) >= kMinCosTheta. A channel that did not step in the previous
 * period, and every position channel when the reference point changes and every attitude
 * channel when the attitude is reset (quat_reset_counter), starts again from its reading:
 * xh1 = y1, xh2 = xh3 = y2, xh4 = 0. Nothing is published: corrector_state(),
 * observer_state() and input() hold the estimates and the readings, and `decotune status`
 * prints them.
 */
#include <px4_platform_common/module.h>
#include <px4_platform_common/module_params.h>
#include <px4_platform_common/px4_work_queue/ScheduledWorkItem.hpp>
#include <drivers/drv_hrt.h>
#include <lib/geo/geo.h>
#include <uORB/Subscription.hpp>
#include <uORB/SubscriptionInterval.hpp>
#include <uORB/topics/parameter_update.h>
#include <uORB/topics/sensor_gps.h>
#include <uORB/topics/vehicle_acceleration.h>
#include <uORB/topics/vehicle_angular_velocity.h>
#include <uORB/topics/vehicle_attitude.h>
#include <uORB/topics/vehicle_local_position.h>

#include <math.h>
#include <string.h>

#include "decotune_estimators.h"

using namespace time_literals;

namespace decotune_detail
{

/* Whether a message stamped t (us since boot, 0: never received) is at most timeout old. */
inline bool fresh(hrt_abstime t, hrt_abstime now, hrt_abstime timeout)
{
	return t != 0 && t <= now && now - t <= timeout;
}

/* Whether two numbers are the same bit for bit (a reference point that changed at all). */
inline bool same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }
inline bool same_bits(float a, float b) { return memcmp(&a, &b, sizeof a) == 0; }

/* The rotation from the FRD body frame to NED of the quaternion q = (w, x, y, z) of
 * vehicle_attitude (Hamilton convention): v_ned = r v_body. */
inline void rotation(const float q[4], float r[3][3])
{
	const float w = q[0];
	const float x = q[1];
	const float y = q[2];
	const float z = q[3];
	r[0][0] = w * w + x * x - y * y - z * z;
	r[0][1] = 2.f * (x * y - w * z);
	r[0][2] = 2.f * (x * z + w * y);
	r[1][0] = 2.f * (x * y + w * z);
	r[1][1] = w * w - x * x + y * y - z * z;
	r[1][2] = 2.f * (y * z - w * x);
	r[2][0] = 2.f * (x * z - w * y);
	r[2][1] = 2.f * (y * z + w * x);
	r[2][2] = w * w - x * x - y * y + z * z;
}

/* angle continued from last: angle + 2 pi k within pi of last, so that an angle that wraps at
 * +-pi (yaw, roll) reads without a 2 pi jump. */
inline float continued(float last, float angle)
{
	const float pi = 3.14159265f;
	float d = angle - last;
	d -= 2.f * pi * floorf((d + pi) / (2.f * pi));
	return last + d;
}

} // namespace decotune_detail

class Decotune : public ModuleBase<Decotune>, public ModuleParams, public px4::ScheduledWorkItem
{
public:
	static constexpr int kChannels = 6; /* x, y, z, psi, theta, phi */

	/* How old a reading may be for a step: a GPS fix (the receiver sends one every 100-200 ms)
	 * is held for 500 ms; the attitude, rates and acceleration, published at the EKF's and the
	 * IMU's rates every few ms, count for 100 ms. */
	static constexpr hrt_abstime kGpsTimeout = 500_ms;
	static constexpr hrt_abstime kImuTimeout = 100_ms;
	/* The Euler angle rates divide by cos(theta): psi, theta, phi do not step below this
	 * (|theta| > 84.3 deg), where the division magnifies the body rates more than tenfold. */
	static constexpr float kMinCosTheta = 0.1f;

	/* A channel's latest reading: y1, y2, h as the last step took them, and whether the latest
	 * period had valid, fresh data (a step). */
	struct Input {
		float y1;
		float y2;
		float h;
		bool valid;
	};

	Decotune() : ModuleParams(nullptr), ScheduledWorkItem(MODULE_NAME, px4::wq_configurations::lp_default) {}
	~Decotune() override = default;

	static int task_spawn(int argc, char *argv[]);
	static int custom_command(int argc, char *argv[]);
	static int print_usage(const char *reason = nullptr);

	bool init();
	int print_status() override;

	/* One sample of channel c (0 x ... 5 phi): y1 the position reading (m or rad), y2 the
	 * velocity reading, h the channel's known input (m/s^2 or rad/s^2), dt the step (s). */
	void step(int c, float y1, float y2, float h, float dt);

	const deco_corrector_state_t &corrector_state(int c) const { return _corrector_state[c]; }
	const deco_observer_state_t &observer_state(int c) const { return _observer_state[c]; }
	const Input &input(int c) const { return _input[c]; }
	uint32_t steps(int c) const { return _steps[c]; }   /* steps taken */
	uint32_t starts(int c) const { return _starts[c]; } /* starts from a reading */

private:
	void Run() override;
	void load_parameters();
	void read_position(hrt_abstime now);
	void read_attitude(hrt_abstime now);
	void start(int c);

	deco_corrector_params_t _corrector[kChannels] {};
	deco_observer_params_t _observer[kChannels] {};
	deco_corrector_state_t _corrector_state[kChannels] {};
	deco_observer_state_t _observer_state[kChannels] {};
	float _ts{0.01f};

	Input _input[kChannels] {};
	bool _running[kChannels] {}; /* stepped in the previous period */
	uint32_t _steps[kChannels] {};
	uint32_t _starts[kChannels] {};

	uORB::SubscriptionInterval _parameter_update_sub{ORB_ID(parameter_update), 1_s};
	uORB::Subscription _gps_sub{ORB_ID(vehicle_gps_position)};
	uORB::Subscription _local_position_sub{ORB_ID(vehicle_local_position)};
	uORB::Subscription _attitude_sub{ORB_ID(vehicle_attitude)};
	uORB::Subscription _angular_velocity_sub{ORB_ID(vehicle_angular_velocity)};
	uORB::Subscription _acceleration_sub{ORB_ID(vehicle_acceleration)};

	sensor_gps_s _gps{};
	vehicle_local_position_s _local_position{};
	vehicle_attitude_s _attitude{};
	vehicle_angular_velocity_s _angular_velocity{};
	vehicle_acceleration_s _acceleration{};

	/* The reference point the position channels were projected about. */
	MapProjection _projection{};
	bool _reference_set{false};
	uint64_t _reference_timestamp{0};
	double _reference_lat{0.0};
	double _reference_lon{0.0};
	float _reference_alt{0.f};
	uint8_t _quat_reset_counter{0};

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

void Decotune::start(int c)
{
	/* From the reading, as decotune's estimator_start: measurement (docs/presets.md); the
	 * flags stay as they were until cleared. */
	_corrector_state[c].x1 = _input[c].y1;
	_corrector_state[c].x2 = _input[c].y2;
	_observer_state[c].x3 = _input[c].y2;
	_observer_state[c].x4 = 0.f;
	_running[c] = true;
	++_starts[c];
}

void Decotune::read_position(hrt_abstime now)
{
	using namespace decotune_detail;

	for (int c = 0; c < 3; ++c) {
		_input[c].valid = false;
	}

	/* The reference point: EKF2's local origin. When it is set or moves, the projected
	 * positions jump, so the position channels start again. */
	const vehicle_local_position_s &lp = _local_position;

	if ((lp.xy_global || lp.z_global)
	    && (!_reference_set || lp.ref_timestamp != _reference_timestamp || !same_bits(lp.ref_lat, _reference_lat)
		|| !same_bits(lp.ref_lon, _reference_lon) || !same_bits(lp.ref_alt, _reference_alt))) {
		_projection.initReference(lp.ref_lat, lp.ref_lon, lp.ref_timestamp);
		_reference_set = true;
		_reference_timestamp = lp.ref_timestamp;
		_reference_lat = lp.ref_lat;
		_reference_lon = lp.ref_lon;
		_reference_alt = lp.ref_alt;

		for (int c = 0; c < 3; ++c) {
			_running[c] = false;
		}
	}

	/* A 3-D fix or better (fix_type 3 and up) with its velocity, fresh; the attitude and the
	 * acceleration for h, fresh. */
	if (!(_gps.fix_type >= 3 && _gps.vel_ned_valid && fresh(_gps.timestamp, now, kGpsTimeout)
	      && fresh(_attitude.timestamp, now, kImuTimeout) && fresh(_acceleration.timestamp, now, kImuTimeout))) {
		return;
	}

	float north = 0.f;
	float east = 0.f;
	_projection.project(_gps.latitude_deg, _gps.longitude_deg, north, east);
	const float down = (float)((double)lp.ref_alt - _gps.altitude_msl_m);

	/* h: the specific force (FRD, gravity included, as an accelerometer reads it) rotated to
	 * NED, plus gravity: the kinematic acceleration the accelerometer measures. */
	float r[3][3];
	rotation(_attitude.q, r);
	const float *f = _acceleration.xyz;
	const float a[3] = {
		r[0][0] * f[0] + r[0][1] * f[1] + r[0][2] * f[2],
		r[1][0] * f[0] + r[1][1] * f[1] + r[1][2] * f[2],
		r[2][0] * f[0] + r[2][1] * f[1] + r[2][2] * f[2] + CONSTANTS_ONE_G,
	};
	const float y1[3] = {north, east, down};
	const float y2[3] = {_gps.vel_n_m_s, _gps.vel_e_m_s, _gps.vel_d_m_s};

	for (int c = 0; c < 3; ++c) {
		if (c < 2 ? lp.xy_global : lp.z_global) {
			_input[c] = Input{y1[c], y2[c], a[c], true};
		}
	}
}

void Decotune::read_attitude(hrt_abstime now)
{
	using namespace decotune_detail;

	for (int c = 3; c < kChannels; ++c) {
		_input[c].valid = false;
	}

	if (!fresh(_attitude.timestamp, now, kImuTimeout) || !fresh(_angular_velocity.timestamp, now, kImuTimeout)) {
		return;
	}

	/* An attitude reset (a yaw reset of EKF2) is a jump of the estimate, not a motion. */
	if (_attitude.quat_reset_counter != _quat_reset_counter) {
		_quat_reset_counter = _attitude.quat_reset_counter;

		for (int c = 3; c < kChannels; ++c) {
			_running[c] = false;
		}
	}

	/* Euler angles 3-2-1 of the rotation body -> NED: psi about down, theta about the new
	 * east, phi about the body's forward axis. */
	float r[3][3];
	rotation(_attitude.q, r);
	const float s = fminf(fmaxf(-r[2][0], -1.f), 1.f);
	const float theta = asinf(s);
	const float phi = atan2f(r[2][1], r[2][2]);
	const float psi = atan2f(r[1][0], r[0][0]);
	const float cos_theta = cosf(theta);

	if (!(cos_theta >= kMinCosTheta)) {
		return;
	}

	/* Body rates (FRD, rad/s) to Euler angle rates, and their derivatives (rad/s^2):
	 *   phi'   = p + tan(theta) A,  theta' = cos(phi) q - sin(phi) r,  psi' = A / cos(theta),
	 *   A = sin(phi) q + cos(phi) r,  A' = sin(phi) q' + cos(phi) r' + phi' theta',
	 *   phi''  = p' + tan(theta) A' + psi' theta' / cos(theta),
	 *   theta'' = cos(phi) q' - sin(phi) r' - phi' A,
	 *   psi''  = A' / cos(theta) + psi' theta' tan(theta). */
	const float *w = _angular_velocity.xyz;
	const float *dw = _angular_velocity.xyz_derivative;
	const float sin_phi = sinf(phi);
	const float cos_phi = cosf(phi);
	const float tan_theta = s / cos_theta;
	const float a = sin_phi * w[1] + cos_phi * w[2];
	const float phi_dot = w[0] + tan_theta * a;
	const float theta_dot = cos_phi * w[1] - sin_phi * w[2];
	const float psi_dot = a / cos_theta;
	const float a_dot = sin_phi * dw[1] + cos_phi * dw[2] + phi_dot * theta_dot;
	const float phi_ddot = dw[0] + tan_theta * a_dot + psi_dot * theta_dot / cos_theta;
	const float theta_ddot = cos_phi * dw[1] - sin_phi * dw[2] - phi_dot * a;
	const float psi_ddot = a_dot / cos_theta + psi_dot * theta_dot * tan_theta;

	/* psi and phi wrap at +-pi: a running channel reads them continued from its last reading. */
	_input[3] = Input{_running[3] ? continued(_input[3].y1, psi) : psi, psi_dot, psi_ddot, true};
	_input[4] = Input{theta, theta_dot, theta_ddot, true};
	_input[5] = Input{_running[5] ? continued(_input[5].y1, phi) : phi, phi_dot, phi_ddot, true};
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

	/* The latest message of each topic; a topic with nothing new keeps the last one, which
	 * the freshness rules of read_position and read_attitude then judge by its timestamp. */
	_gps_sub.update(&_gps);
	_local_position_sub.update(&_local_position);
	_attitude_sub.update(&_attitude);
	_angular_velocity_sub.update(&_angular_velocity);
	_acceleration_sub.update(&_acceleration);

	const hrt_abstime now = hrt_absolute_time();
	read_position(now);
	read_attitude(now);

	for (int c = 0; c < kChannels; ++c) {
		if (!_input[c].valid) {
			_running[c] = false;
			continue;
		}

		if (!_running[c]) {
			start(c);
		}

		step(c, _input[c].y1, _input[c].y2, _input[c].h, _ts);
		++_steps[c];
	}
}

int Decotune::print_status()
{
	static const char *const names[kChannels] = {"x", "y", "z", "psi", "theta", "phi"};
	PX4_INFO("Ts %.4f s, scheme %d; GPS fix type %d, velocity %s", (double)_ts, (int)_param_scheme.get(),
		 (int)_gps.fix_type, _gps.vel_ned_valid ? "valid" : "invalid");

	for (int c = 0; c < kChannels; ++c) {
		PX4_INFO("%-5s %s: y1 %.4f y2 %.4f h %.4f; xh1 %.4f xh2 %.4f xh3 %.4f xh4 %.4f; steps %u starts %u flags %d",
			 names[c], _input[c].valid ? "steps" : "waits", (double)_input[c].y1, (double)_input[c].y2,
			 (double)_input[c].h, (double)_corrector_state[c].x1, (double)_corrector_state[c].x2,
			 (double)_observer_state[c].x3, (double)_observer_state[c].x4, (unsigned)_steps[c],
			 (unsigned)_starts[c], (int)(_corrector_state[c].flags | _observer_state[c].flags));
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
