// Tests of decotune::presets: the shipped files, overrides, round trips through to_yaml, the
// refusal of bad input with a useful message, and atomic writes.
#include "decotune/presets/presets.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "decotune/engine/simulator.hpp"
#include "decotune/presets/atomic_file.hpp"

namespace decotune::presets {
namespace {

namespace fs = std::filesystem;

/// A fresh empty folder, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::random_device device;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("decotune_presets_test_" + std::string(info ? info->name() : "x") + "_" +
             std::to_string(device()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const noexcept { return path_; }
  [[nodiscard]] std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(path_))
      names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  fs::path path_;
};

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const fs::path kSourceDir{DECOTUNE_SOURCE_DIR};

// A small valid preset. Line numbers of the bad-input cases below refer to this layout.
constexpr const char* kMinimal =
    "name: t\n"                                                 // 1
    "estimators:\n"                                             // 2
    "  sample_period_s: 0.01\n"                                 // 3
    "  discretisation: rk4\n"                                   // 4
    "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"  // 5
    "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n";  // 6

/// kMinimal with the first `from` replaced by `to`.
std::string minimal_with(const std::string& from, const std::string& to) {
  std::string text = kMinimal;
  const auto at = text.find(from);
  if (at == std::string::npos)
    ADD_FAILURE() << "no '" << from << "' in the minimal preset";
  else
    text.replace(at, from.size(), to);
  return text;
}

// ---------------------------------------------------------------------------------------------
// The shipped files

TEST(Presets, PaperPresetHasThePaperValuesOnEveryChannel) {
  const Preset p = load_preset("paper");
  EXPECT_EQ(p.name, "paper");
  for (Channel c : kAllChannels) {
    SCOPED_TRACE(std::string(to_string(c)));
    const ChannelEstimators& e = p.estimators[c];
    EXPECT_EQ(e.corrector.k1, 1.0);
    EXPECT_EQ(e.corrector.k2, 30.0);
    EXPECT_EQ(e.corrector.eps_c, 1.0 / 1.2);
    EXPECT_EQ(e.corrector.alpha_c, 0.1);
    EXPECT_EQ(e.observer.k3, 20.0);
    EXPECT_EQ(e.observer.k4, 4.0);
    EXPECT_EQ(e.observer.eps_o, 1.0 / 1.1);
    EXPECT_EQ(e.observer.alpha_o, 0.6);
  }
  EXPECT_EQ(p.control.kp1, 2.5);
  EXPECT_EQ(p.control.kp2, 4.0);
  EXPECT_EQ(p.control.ka1, 2.5);
  EXPECT_EQ(p.control.ka2, 4.0);
  EXPECT_EQ(p.estimators.sample_period_s, 0.01);
  EXPECT_EQ(p.estimators.discretisation, Discretisation::kSemiImplicit);
  EXPECT_EQ(p.scenario, load_scenario("gps-large-error"));
}

TEST(Presets, BuiltinNames) {
  EXPECT_EQ(builtin_preset_names(), std::vector<std::string>{"paper"});
  EXPECT_EQ(builtin_scenario_names(), (std::vector<std::string>{"gps-large-error", "paper-flight",
                                                                "paper-uncertainty", "step"}));
}

TEST(Presets, BuiltinScenariosLoadAndAreValid) {
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(name);
    EXPECT_EQ(scenario_name(s), name);
    std::string why;
    EXPECT_TRUE(std::visit([&why](const auto& x) { return is_valid(x, &why); }, s)) << why;
    // The compiled-in copy is the shipped file.
    const fs::path file = kSourceDir / "presets" / "scenarios" / (name + ".yaml");
    EXPECT_EQ(load_scenario(file.string()), s);
  }
  const auto gps = std::get<DoubleIntegratorScenario>(load_scenario("gps-large-error"));
  EXPECT_EQ(gps.duration_s, 60.0);
  EXPECT_EQ(gps.x2_initial_m_per_s, 1.0);
  ASSERT_EQ(gps.uncertainty.components.size(), 3u);
  EXPECT_EQ(gps.uncertainty.components[2].kind, SignalComponent::Kind::kRandom);
  EXPECT_EQ(gps.uncertainty.components[2].count, 16);
  ASSERT_EQ(gps.measurement_error.components.size(), 2u);
  EXPECT_EQ(gps.measurement_error.components[0].kind, ErrorComponent::Kind::kGaussMarkov);
  EXPECT_EQ(gps.measurement_error.components[0].tau_s, 60.0);
  EXPECT_EQ(gps.position_sensor.rate_hz, 5.0);
  EXPECT_EQ(gps.position_sensor.dropout.probability, 0.02);
  EXPECT_EQ(gps.velocity_sensor.noise.kind, NoiseKind::kLaplace);
  EXPECT_EQ(gps.velocity_sensor.bias, 0.005);

  const auto step = std::get<DoubleIntegratorScenario>(load_scenario("step"));
  ASSERT_EQ(step.uncertainty.components.size(), 2u);
  EXPECT_EQ(step.uncertainty.components[1].kind, SignalComponent::Kind::kStep);
  EXPECT_EQ(step.uncertainty.components[1].time_s, 6.0);
  EXPECT_EQ(step.uncertainty.components[1].value, -1.5);
  EXPECT_TRUE(step.known_input.components.empty());
}

TEST(Presets, ShippedPaperFileEqualsTheBuiltin) {
  EXPECT_EQ(load_preset((kSourceDir / "presets" / "paper.yaml").string()), load_preset("paper"));
}

// ---------------------------------------------------------------------------------------------
// Overrides

TEST(Presets, PerChannelOverridesReplaceOnlyTheirFields) {
  const Preset p = parse_preset(std::string(kMinimal) +
                                    "  channels:\n"
                                    "    psi: {corrector: {k1: 0.5}}\n"
                                    "    z:\n"
                                    "      observer: {inv_eps_o: 2, k3: 7}\n",
                                "test.yaml");
  const ChannelEstimators& x = p.estimators[Channel::kX];
  EXPECT_EQ(x.corrector, (CorrectorParams{1.0, 30.0, 0.1, 0.8}));
  EXPECT_EQ(x.observer, (ObserverParams{20.0, 4.0, 0.6, 0.9}));
  EXPECT_EQ(p.estimators[Channel::kPsi].corrector, (CorrectorParams{0.5, 30.0, 0.1, 0.8}));
  EXPECT_EQ(p.estimators[Channel::kPsi].observer, x.observer);
  EXPECT_EQ(p.estimators[Channel::kZ].observer, (ObserverParams{7.0, 4.0, 0.6, 0.5}));
  EXPECT_EQ(p.estimators[Channel::kZ].corrector, x.corrector);
  for (Channel c : {Channel::kY, Channel::kTheta, Channel::kPhi}) EXPECT_EQ(p.estimators[c], x);
  // Fields left out take the engine's defaults.
  EXPECT_EQ(p.control, ControlGains{});
  EXPECT_EQ(p.estimators.discretisation, Discretisation::kRk4);
}

TEST(Presets, ScenarioOverrideReplacesListsAndMergesMaps) {
  const Preset p = parse_preset(std::string(kMinimal) +
                                    "scenario:\n"
                                    "  base: step\n"
                                    "  duration_s: 5\n"
                                    "  uncertainty: [{type: constant, value: 0.25}]\n"
                                    "  position_sensor: {noise: {std: 0.2}}\n"
                                    "  velocity_sensor: {noise: {type: student-t, scale: 0.1}}\n",
                                "test.yaml");
  auto expected = std::get<DoubleIntegratorScenario>(load_scenario("step"));
  expected.duration_s = 5.0;
  expected.uncertainty.components = {
      SignalComponent{.kind = SignalComponent::Kind::kConstant, .value = 0.25}};
  expected.position_sensor.noise.std = 0.2;  // type (gaussian) and rate kept from the base
  expected.velocity_sensor.noise = NoiseModel{.kind = NoiseKind::kStudentT, .scale = 0.1};
  EXPECT_EQ(p.scenario, Scenario(expected));
}

TEST(Presets, NoScenarioBlockMeansGpsLargeError) {
  EXPECT_EQ(parse_preset(kMinimal, "test.yaml").scenario, load_scenario("gps-large-error"));
}

TEST(Presets, ScenarioBaseFileIsFoundBesideThePreset) {
  TempDir dir;
  auto s = std::get<DoubleIntegratorScenario>(load_scenario("step"));
  s.name = "mine";
  s.duration_s = 3.0;
  write_file_atomic(dir.path() / "mine.yaml", to_yaml(s));
  write_file_atomic(dir.path() / "p.yaml",
                    std::string(kMinimal) + "scenario: {base: mine.yaml, settle_after_s: 0.5}\n");
  const Preset p = load_preset((dir.path() / "p.yaml").string());
  s.settle_after_s = 0.5;
  EXPECT_EQ(p.scenario, Scenario(s));

  // A problem inside the base file is reported in that file.
  write_file_atomic(dir.path() / "mine.yaml", "name: mine\nduration_s: -1\n");
  try {
    (void)load_preset((dir.path() / "p.yaml").string());
    ADD_FAILURE() << "no PresetError";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.file(), (dir.path() / "mine.yaml").string());
    EXPECT_EQ(e.field(), "duration_s");
    EXPECT_EQ(e.line(), 2);
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips

Preset reparse(const Preset& p) { return parse_preset(to_yaml(p), "written.yaml"); }

TEST(Presets, TolerancesAreReadWrittenAndChecked) {
  const Preset p =
      parse_preset(std::string(kMinimal) + "tolerances: {chatter_max: 0.05}\n", "t.yaml");
  EXPECT_EQ(p.tolerances.chatter_max, 0.05);
  EXPECT_EQ(p.tolerances.sensing_error_max, DesignTolerances{}.sensing_error_max);
  EXPECT_EQ(parse_preset(to_yaml(p), "again.yaml"), p);
  try {
    (void)parse_preset(std::string(kMinimal) + "tolerances: {chatter_max: -1}\n", "t.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.field(), "tolerances.chatter_max") << e.what();
  }
  EXPECT_EQ(load_preset("paper").tolerances, DesignTolerances{});
}

TEST(Presets, PaperRoundTrips) {
  const Preset p = load_preset("paper");
  const std::string text = to_yaml(p);
  EXPECT_EQ(text.rfind("# ", 0), 0u) << "starts with a header comment";
  EXPECT_NE(text.find("eps_c: "), std::string::npos);
  EXPECT_EQ(text.find("inv_eps"), std::string::npos);
  EXPECT_EQ(parse_preset(text, "written.yaml"), p);
}

/// A scenario using every signal, error and noise kind with values that need all 17 digits.
DoubleIntegratorScenario every_kind_scenario() {
  using SK = SignalComponent::Kind;
  using EK = ErrorComponent::Kind;
  DoubleIntegratorScenario s;
  s.name = "every kind: \"quoted\", # not a comment";
  s.description = "null";
  s.channel = Channel::kTheta;
  s.duration_s = 0.1 + 0.2;
  s.plant_step_s = 1e-5 / 3.0;
  s.settle_after_s = 0.0;
  s.position_tolerance_m = 1e-300;
  s.uncertainty_tolerance = std::numeric_limits<double>::denorm_min();
  s.x1_initial_m = -1e300;
  s.x2_initial_m_per_s = -0.0;
  s.estimator_start = EstimatorStart::kMeasurement;
  s.known_input.components = {{.kind = SK::kConstant, .value = 1.0 / 3.0},
                              {.kind = SK::kRamp, .start_s = 1.0, .end_s = 2.5, .slope = -0.7},
                              {.kind = SK::kRamp, .slope = 2.0}};  // end_s at its default 1e300
  s.uncertainty.components = {{.kind = SK::kSine,
                               .amplitude = 0.3,
                               .frequency_hz = 1.0 / (2.0 * std::numbers::pi),
                               .phase_rad = std::numbers::pi},
                              {.kind = SK::kStep, .value = -2.0, .time_s = 4.0},
                              {.kind = SK::kRandom, .rms = 0.05, .bandwidth_hz = 0.5, .count = 7}};
  s.measurement_error.bound_m = 15.0;
  s.measurement_error.components = {
      {.kind = EK::kConstant, .value = 3.0},
      {.kind = EK::kStep, .value = -1.0, .time_s = 10.0},
      {.kind = EK::kSine, .amplitude = 2.0, .frequency_hz = 0.01, .phase_rad = 0.5},
      {.kind = EK::kDrift, .rate_per_s = 0.02},
      {.kind = EK::kJumps, .amplitude = 10.0, .rate_hz = 0.03},
      {.kind = EK::kGaussMarkov, .std = 8.0, .tau_s = 60.0}};
  s.position_sensor = {.rate_hz = 5.0,
                       .bias = 0.25,
                       .noise = {.kind = NoiseKind::kOutlierMixture,
                                 .std = 1.5,
                                 .outlier_probability = 0.01,
                                 .outlier_std = 30.0},
                       .dropout = {.probability = 0.02, .mean_duration_s = 2.0}};
  s.velocity_sensor = {.rate_hz = 50.0,
                       .bias = -0.005,
                       .noise = {.kind = NoiseKind::kStudentT, .scale = 0.04, .dof = 2.5},
                       .dropout = {}};
  return s;
}

TEST(Presets, PresetWithOverridesAndEveryKindRoundTrips) {
  Preset p = load_preset("paper");
  p.name = "tuned";
  p.description = "";
  p.estimators.discretisation = Discretisation::kForwardEuler;
  p.estimators.sample_period_s = 1.0 / 300.0;
  p.estimators[Channel::kPsi].corrector.k1 = 0.5;
  p.estimators[Channel::kPhi].observer = {0.1, 0.2, 0.3, 0.4};
  p.control.ka2 = 0.0;
  p.scenario = every_kind_scenario();
  ASSERT_EQ(reparse(p), p);

  // Every noise kind, one at a time.
  const NoiseModel models[] = {{.kind = NoiseKind::kNone},
                               {.kind = NoiseKind::kGaussian, .std = 0.1},
                               {.kind = NoiseKind::kLaplace, .std = 0.2},
                               {.kind = NoiseKind::kStudentT, .scale = 0.3, .dof = 4.0},
                               {.kind = NoiseKind::kUniform, .std = 0.4},
                               {.kind = NoiseKind::kOutlierMixture,
                                .std = 0.5,
                                .outlier_probability = 0.5,
                                .outlier_std = 6.0}};
  for (const NoiseModel& m : models) {
    SCOPED_TRACE(std::string(to_string(m.kind)));
    std::get<DoubleIntegratorScenario>(p.scenario).velocity_sensor.noise = m;
    EXPECT_EQ(reparse(p), p);
    EXPECT_EQ(parse_scenario(to_yaml(p.scenario), "s.yaml"), p.scenario);
  }
}

TEST(Presets, ScenariosRoundTrip) {
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    EXPECT_EQ(parse_scenario(to_yaml(s), "written.yaml"), s) << name;
  }
  const DoubleIntegratorScenario s = every_kind_scenario();
  EXPECT_EQ(parse_scenario(to_yaml(s), "written.yaml"), Scenario(s));
}

TEST(Presets, OnlyDifferingChannelsAreWritten) {
  Preset p = load_preset("paper");
  p.estimators[Channel::kZ].observer.k4 = 5.0;
  const std::string text = to_yaml(p);
  EXPECT_NE(text.find("    z:\n      observer: {k4: 5}\n"), std::string::npos) << text;
  for (const char* other : {"    x:", "    y:", "    psi:", "    theta:", "    phi:"}) {
    EXPECT_EQ(text.find(other), std::string::npos) << other;
  }
}

// ---------------------------------------------------------------------------------------------
// Bad input

struct BadInput {
  const char* name;
  std::string text;
  std::string field;        ///< e.field(), the path in the message
  std::string expectation;  ///< a part of what() after the field
  int line;
};

std::string nested(int depth) {
  return "name: " + std::string(static_cast<std::size_t>(depth), '[') +
         std::string(static_cast<std::size_t>(depth), ']') + "\n";
}

std::string indented_maps(int depth) {
  std::string text;
  for (int i = 0; i < depth; ++i) text += std::string(static_cast<std::size_t>(i), ' ') + "a:\n";
  return text;
}

std::string dashes(int depth) {
  std::string text;
  for (int i = 0; i < depth; ++i) text += "- ";
  return text + "1\n";
}

const std::string kScenario = std::string(kMinimal) + "scenario:\n  base: step\n";  // 7-8

std::vector<BadInput> bad_inputs() {
  return {
      {"malformed", "name: [1, 2\nestimators: 3\n", "",
       "expected well-formed YAML, got a syntax error", 2},
      {"empty", "", "",
       "expected a map of preset fields (name, description, estimators, control, "
       "tolerances, tuning, scenario), got an empty document",
       1},
      {"only_comments", "# nothing\n", "", "got an empty document", 1},
      {"binary_junk", std::string("\x00\xff\xfe\x01garbage\x7f", 12), "",
       "expected well-formed YAML", 1},
      {"binary_scalar", std::string("\x89PNG\r\n\x1a\n", 8), "", "expected a map of preset fields",
       1},
      {"root_is_list", "- 1\n- 2\n", "", "expected a map of preset fields", 1},
      {"two_documents", std::string(kMinimal) + "---\nname: u\n", "",
       "expected a single YAML document, got more than one", 7},
      // yaml-cpp 0.7's LoadAll() allocates without end on these (jbeder/yaml-cpp#1040).
      {"stray_comma", ",x\n", "", "got a syntax error: ',' outside a flow collection", 1},
      {"stray_comma_after_node", "[a], b\n", "", "',' outside a flow collection", 1},
      {"string_for_number", minimal_with("k1: 1", "k1: abc"), "estimators.corrector.k1",
       "expected a finite number >= 0, got 'abc'", 5},
      {"quoted_number", minimal_with("k1: 1", "k1: \"1\""), "estimators.corrector.k1",
       "got '1' (a quoted string)", 5},
      {"list_for_map", "estimators: [1]\n", "estimators",
       "expected a map of estimator settings (sample_period_s, discretisation, corrector, "
       "observer, channels), got a list",
       1},
      {"map_for_list", kScenario + "  uncertainty: {type: sine}\n", "scenario.uncertainty",
       "expected a list of signal components, got a map", 9},
      {"map_for_string", "name: {a: 1}\n", "name", "expected a string, got a map", 1},
      {"not_utf8", "name: t\ndescription: \"a\tb\xff\"\n", "description",
       "expected a string of UTF-8 text, got 'a\\x09b\\xFF' (a quoted string)", 2},
      {"nan", minimal_with("k2: 30", "k2: .nan"), "estimators.corrector.k2",
       "expected a finite number >= 0, got '.nan'", 5},
      {"inf", minimal_with("0.01", ".inf"), "estimators.sample_period_s",
       "expected a finite number > 0, got '.inf'", 3},
      {"out_of_range", minimal_with("k1: 1", "k1: 1e400"), "estimators.corrector.k1",
       "within the range of a double, got '1e400'", 5},
      {"negative_period", minimal_with("0.01", "-0.01"), "estimators.sample_period_s",
       "expected a finite number > 0, got '-0.01'", 3},
      {"zero_duration", kScenario + "  duration_s: 0\n", "scenario.duration_s",
       "expected a finite number > 0, got '0'", 9},
      {"zero_rate", kScenario + "  velocity_sensor: {rate_hz: 0}\n",
       "scenario.velocity_sensor.rate_hz", "expected a finite number > 0, got '0'", 9},
      {"eps_zero", minimal_with("eps_c: 0.8", "eps_c: 0"), "estimators.corrector.eps_c",
       "expected a finite number > 0, got '0'", 5},
      {"inv_eps_negative", minimal_with("eps_c: 0.8", "inv_eps_c: -1"),
       "estimators.corrector.inv_eps_c", "expected a finite number > 0, got '-1'", 5},
      {"eps_and_inv_eps", minimal_with("eps_c: 0.8", "eps_c: 0.8, inv_eps_c: 1.2"),
       "estimators.corrector.inv_eps_c", "expected either eps_c or inv_eps_c, got both", 5},
      {"no_eps", minimal_with(", eps_c: 0.8", ""), "estimators.corrector.eps_c",
       "expected eps_c or inv_eps_c (a finite number > 0), got no value (the field is required)",
       5},
      {"missing_gain", minimal_with("k3: 20, ", ""), "estimators.observer.k3",
       "got no value (the field is required)", 6},
      {"missing_estimators", "name: t\n", "estimators", "expected a map of estimator settings", 1},
      {"alpha_above_one", minimal_with("alpha_o: 0.6", "alpha_o: 1.5"),
       "estimators.observer.alpha_o", "expected a number in [0, 1], got '1.5'", 6},
      {"negative_gain", minimal_with("k2: 30", "k2: -30"), "estimators.corrector.k2",
       "expected a finite number >= 0, got '-30'", 5},
      {"negative_control_gain", std::string(kMinimal) + "control: {kp1: -1}\n", "control.kp1",
       "expected a finite number >= 0, got '-1'", 7},
      {"unknown_key", minimal_with("k1: 1", "k11: 1"), "estimators.corrector.k11",
       "expected one of the corrector parameters (k1, k2, alpha_c, eps_c, inv_eps_c), got 'k11' "
       "(did you mean 'k1'?)",
       5},
      {"unknown_top_key", minimal_with("estimators:", "estimator:"), "estimator",
       "(did you mean 'estimators'?)", 2},
      {"duplicate_key", minimal_with("k2: 30", "k2: 30, k2: 31"), "estimators.corrector.k2",
       "expected each key at most once, got 'k2' again (first at line 5)", 5},
      {"unknown_discretisation", minimal_with("rk4", "rk5"), "estimators.discretisation",
       "expected a discretisation (forward-euler, rk4, semi-implicit), got 'rk5' "
       "(did you mean 'rk4'?)",
       4},
      {"unknown_channel", std::string(kMinimal) + "  channels: {thta: {corrector: {k1: 2}}}\n",
       "estimators.channels.thta",
       "expected one of the channels (x, y, z, psi, theta, phi), got 'thta' "
       "(did you mean 'theta'?)",
       7},
      {"unknown_scenario_channel", kScenario + "  channel: w2\n", "scenario.channel",
       "expected a channel (x, y, z, psi, theta, phi), got 'w2'", 9},
      {"unknown_component_type", kScenario + "  uncertainty: [{type: sin, amplitude: 1}]\n",
       "scenario.uncertainty[0].type",
       "expected a signal component type (constant, sine, step, ramp, random), got 'sin' "
       "(did you mean 'sine'?)",
       9},
      {"missing_component_type", kScenario + "  known_input:\n    - {value: 1}\n",
       "scenario.known_input[0].type", "expected a signal component type", 10},
      {"field_not_of_the_type",
       kScenario + "  uncertainty:\n    - {type: step}\n"
                   "    - {type: sine, slope: 1}\n",
       "scenario.uncertainty[1].slope",
       "expected one of the fields of a sine signal component (type, amplitude, frequency_hz, "
       "phase_rad), got 'slope'",
       11},
      {"error_field_not_of_the_type",
       kScenario + "  measurement_error: {components: [{type: drift, tau_s: 1}]}\n",
       "scenario.measurement_error.components[0].tau_s",
       "expected one of the fields of a drift measurement error component (type, rate_per_s)", 9},
      {"unknown_noise_type", kScenario + "  position_sensor:\n    noise: {type: gausian}\n",
       "scenario.position_sensor.noise.type", "got 'gausian' (did you mean 'gaussian'?)", 10},
      {"noise_field_not_of_the_type",
       kScenario + "  position_sensor:\n    noise: {type: none, std: 1}\n",
       "scenario.position_sensor.noise.std",
       "expected one of the fields of noise type none (type), got 'std'", 10},
      {"probability_above_one", kScenario + "  position_sensor: {dropout: {probability: 2}}\n",
       "scenario.position_sensor.dropout.probability", "expected a number in [0, 1], got '2'", 9},
      {"count_not_integer", kScenario + "  uncertainty: [{type: random, count: 2.5}]\n",
       "scenario.uncertainty[0].count", "expected an integer in [1, 4096], got '2.5'", 9},
      {"unknown_estimator_start", kScenario + "  estimator_start: measurment\n",
       "scenario.estimator_start", "(did you mean 'measurement'?)", 9},
      {"unknown_plant", kScenario + "  plant: rocket\n", "scenario.plant",
       "expected a plant type (double-integrator, quadrotor), got 'rocket'", 9},
      {"plant_other_than_the_base", kScenario + "  plant: quadrotor\n", "scenario.plant",
       "expected double-integrator, the plant of the base scenario 'step', got 'quadrotor'", 9},
      {"quadrotor_key_on_a_double_integrator_base", kScenario + "  vehicle: {m: 1}\n",
       "scenario.vehicle",
       "got 'vehicle', a field of a quadrotor scenario (this scenario's plant is "
       "double-integrator)",
       9},
      {"unknown_base", minimal_with("name: t\n", "name: t\nscenario: {base: stepp}\n"),
       "scenario.base",
       "expected a built-in scenario name (gps-large-error, paper-flight, paper-uncertainty, "
       "step) or a readable YAML file, got "
       "'stepp', a file that cannot be opened",
       2},
      {"deep_flow_nesting", nested(5000), "", "expected YAML nested at most 64 levels deep", 1},
      {"deep_block_nesting", dashes(5000), "", "expected YAML nested at most 64 levels deep", 1},
      {"deep_indented_maps", indented_maps(3000), "", "expected YAML nested at most 64 levels deep",
       65},
  };
}

TEST(Presets, BadInputIsRefusedWithFieldExpectationAndLine) {
  for (const BadInput& bad : bad_inputs()) {
    SCOPED_TRACE(bad.name);
    try {
      (void)parse_preset(bad.text, "test.yaml");
      ADD_FAILURE() << "accepted";
    } catch (const PresetError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), "test.yaml");
      EXPECT_EQ(e.field(), bad.field) << what;
      EXPECT_EQ(e.line(), bad.line) << what;
      EXPECT_GT(e.column(), 0) << what;
      const std::string head = "test.yaml:" + std::to_string(e.line()) + ":" +
                               std::to_string(e.column()) + ": " +
                               (bad.field.empty() ? "" : bad.field + ": ") + "expected ";
      EXPECT_EQ(what.rfind(head, 0), 0u) << what;
      EXPECT_NE(what.find(bad.expectation), std::string::npos) << what;
    }
  }
}

TEST(Presets, MessageFormatIsExact) {
  try {
    (void)parse_preset(minimal_with("k1: 1", "k1: abc"), "test.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_STREQ(e.what(),
                 "test.yaml:5:19: estimators.corrector.k1: expected a finite number >= 0, "
                 "got 'abc'");
  }
  try {
    (void)parse_scenario(
        "name: s\nuncertainty:\n  - {type: sine, amplitude: 1}\n"
        "  - {type: sine, amplitud: 2}\n",
        "s.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_STREQ(e.what(),
                 "s.yaml:4:18: uncertainty[1].amplitud: expected one of the fields of a sine "
                 "signal component (type, amplitude, frequency_hz, phase_rad), got 'amplitud' "
                 "(did you mean 'amplitude'?)");
  }
}

TEST(Presets, ModerateNestingIsAParseNotANestingError) {
  // 60 levels is within the limit: refused for its type, not for its depth.
  try {
    (void)parse_preset(nested(60), "test.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.field(), "name");
  }
}

TEST(Presets, BlockScalarTextIsNotCountedAsNesting) {
  // A literal block whose lines are indented ever deeper is text, not structure.
  std::string art;
  for (int i = 0; i < 100; ++i) art += std::string(static_cast<std::size_t>(i), ' ') + "-\n";
  std::string block;
  for (int i = 0; i < 100; ++i) block += std::string(static_cast<std::size_t>(i) + 2, ' ') + "-\n";
  const Preset p =
      parse_preset(minimal_with("name: t\n", "name: t\ndescription: |\n" + block), "test.yaml");
  EXPECT_EQ(p.description, art);
}

TEST(Presets, MissingFileAndDirectoryAreRefused) {
  TempDir dir;
  const std::string missing = (dir.path() / "absent.yaml").string();
  try {
    (void)load_preset(missing);
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.file(), missing);
    EXPECT_EQ(e.field(), "");
    EXPECT_NE(std::string(e.what()).find(
                  "expected a built-in preset name (paper) or a readable YAML file"),
              std::string::npos)
        << e.what();
  }
  try {
    (void)load_preset("papr");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_NE(std::string(e.what()).find("(did you mean 'paper'?)"), std::string::npos) << e.what();
  }
  try {
    (void)load_preset(dir.path().string());
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.file(), dir.path().string());
    EXPECT_NE(std::string(e.what()).find("or a readable YAML file, got a directory"),
              std::string::npos)
        << e.what();
  }
  try {
    (void)load_scenario("gps");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_NE(std::string(e.what()).find("a built-in scenario name (gps-large-error, "
                                         "paper-flight, paper-uncertainty, step)"),
              std::string::npos)
        << e.what();
  }
}

TEST(Presets, BuiltinSourcesAreNamedInMessages) {
  try {
    (void)parse_preset(
        minimal_with("name: t\n", "name: t\nscenario: {base: step, duration_s: 0}\n"),
        "builtin:paper");
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("builtin:paper:2:", 0), 0u) << e.what();
  }
}

TEST(Presets, MutatedFilesNeverEscapeAsOtherExceptions) {
  // Deterministic byte-level mutations of the paper preset: each must parse or be refused with
  // a PresetError; nothing else may escape.
  const std::string original = read_all(kSourceDir / "presets" / "paper.yaml");
  std::mt19937 rng(12345);
  const std::string alphabet = "[]{}:,-#&*!|>'\"%@` \n\t.0123456789eE+~?abc\\";
  for (int i = 0; i < 300; ++i) {
    std::string text = original;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0:
          text[at] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          text.insert(at, 1, alphabet[rng() % alphabet.size()]);
          break;
        default:
          text.erase(at, 1 + rng() % 8);
          break;
      }
    }
    try {
      (void)parse_preset(text, "mutated.yaml");
    } catch (const PresetError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation " << i << " threw " << e.what();
    }
  }
}

// ---------------------------------------------------------------------------------------------
// did_you_mean

TEST(Presets, DidYouMean) {
  const std::vector<std::string> keys{"k1", "k2", "alpha_c", "eps_c", "inv_eps_c"};
  EXPECT_EQ(did_you_mean("k11", keys), "k1");
  EXPECT_EQ(did_you_mean("alpah_c", keys), "alpha_c");
  EXPECT_EQ(did_you_mean("alpha", keys), "");  // distance 2 > max(1, 5 / 3)
  EXPECT_EQ(did_you_mean("inv_eps", keys), "inv_eps_c");
  EXPECT_EQ(did_you_mean("gamma", keys), "");
  EXPECT_EQ(did_you_mean("discretisaton", {"discretisation", "estimators"}), "discretisation");
  EXPECT_EQ(did_you_mean("x", {}), "");
}

// ---------------------------------------------------------------------------------------------
// write_file_atomic

TEST(Presets, WriteFileAtomicWritesTheWholeTextAndReplaces) {
  TempDir dir;
  const fs::path file = dir.path() / "out.yaml";
  std::string big(300000, 'a');
  big += "end";
  write_file_atomic(file, big);
  EXPECT_EQ(read_all(file), big);
  write_file_atomic(file, "short\n");
  EXPECT_EQ(read_all(file), "short\n");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.yaml"});
}

TEST(Presets, WriteFileAtomicLeavesNothingOnFailure) {
  TempDir dir;
  const fs::path in_missing_dir = dir.path() / "no" / "such" / "out.yaml";
  try {
    write_file_atomic(in_missing_dir, "text");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(in_missing_dir.string()), std::string::npos) << e.what();
  }
  EXPECT_TRUE(dir.entries().empty());

  // The rename fails (the target is a non-empty folder) after the temporary file was written.
  fs::create_directories(dir.path() / "target" / "inside");
  EXPECT_THROW(write_file_atomic(dir.path() / "target", "text"), std::runtime_error);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"target"});
}

// commit_all on a folder holding an earlier output: when a later file cannot be put in place
// (here its target is a non-empty folder), the files already replaced get their old contents
// back, a file that was new is removed, and no hidden copy or temporary file is left.
TEST(Presets, CommitAllPutsTheOldOutputBackWhenALaterFileFails) {
  TempDir dir;
  write_file_atomic(dir.path() / "a.txt", "old a\n");
  fs::create_directories(dir.path() / "c" / "inside");
  AtomicFile a(dir.path() / "a.txt"), b(dir.path() / "b.txt"), c(dir.path() / "c");
  a.stream() << "new a\n";
  b.stream() << "new b\n";
  c.stream() << "new c\n";
  AtomicFile* const files[] = {&a, &b, &c};
  EXPECT_THROW(commit_all(files), std::runtime_error);
  EXPECT_EQ(read_all(dir.path() / "a.txt"), "old a\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "c"}));

  // All in place: the new output, and no copy of the old one left.
  AtomicFile a2(dir.path() / "a.txt"), b2(dir.path() / "b.txt");
  a2.stream() << "new a\n";
  b2.stream() << "new b\n";
  AtomicFile* const both[] = {&a2, &b2};
  commit_all(both);
  EXPECT_EQ(read_all(dir.path() / "a.txt"), "new a\n");
  EXPECT_EQ(read_all(dir.path() / "b.txt"), "new b\n");
  EXPECT_EQ(dir.entries(), (std::vector<std::string>{"a.txt", "b.txt", "c"}));
}

}  // namespace
}  // namespace decotune::presets
