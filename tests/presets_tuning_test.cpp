// Tests of a preset's `tuning:` section (decotune::tuning::TuningSpec): the defaults when it is
// absent, the shipped paper preset's section, round trips through to_yaml with every field away
// from its default, tied and per-channel parameters, and the refusal of bad input with file,
// line, field and expectation (the reader's own checks and TuningSpec::is_valid's, reported at
// the field it names).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "decotune/tuning/optimizer.hpp"
#include "decotune/tuning/problem.hpp"

namespace decotune::presets {
namespace {

namespace fs = std::filesystem;
using tuning::Aggregation;
using tuning::Algorithm;
using tuning::FreeParameter;
using tuning::Quantity;
using tuning::TuningSpec;

const fs::path kSourceDir{DECOTUNE_SOURCE_DIR};

// A small valid preset; the `tuning:` sections below start on line 7.
constexpr const char* kMinimal =
    "name: t\n"                                                 // 1
    "estimators:\n"                                             // 2
    "  sample_period_s: 0.01\n"                                 // 3
    "  discretisation: rk4\n"                                   // 4
    "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"  // 5
    "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n";  // 6

/// kMinimal followed by `tuning` (whose first line is line 7).
std::string with_tuning(const std::string& tuning) { return std::string(kMinimal) + tuning; }

Preset parse(const std::string& text) { return parse_preset(text, "test.yaml"); }
Preset reparse(const Preset& p) { return parse_preset(to_yaml(p), "written.yaml"); }

TEST(PresetsTuning, DefaultsWhenAbsent) {
  EXPECT_EQ(parse(kMinimal).tuning, TuningSpec{});
  EXPECT_EQ(parse(with_tuning("tuning:\n")).tuning, TuningSpec{});
  EXPECT_EQ(parse(with_tuning("tuning: {}\n")).tuning, TuningSpec{});
  EXPECT_EQ(parse(with_tuning("tuning: {objective: {}, constraints: {}, seeds: {}, "
                              "optimizer: {}}\n"))
                .tuning,
            TuningSpec{});
  EXPECT_EQ(TuningSpec{}.parameters, tuning::default_parameters());
}

TEST(PresetsTuning, PaperSectionEqualsTheDefaults) {
  const Preset paper = load_preset("paper");
  EXPECT_EQ(paper.tuning, TuningSpec{});
  EXPECT_EQ(load_preset((kSourceDir / "presets" / "paper.yaml").string()).tuning, TuningSpec{});
  // The section is there, written out, rather than left to the defaults: change one value of
  // the file and the preset changes.
  const Preset edited = parse_preset(
      "name: p\nestimators:\n  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
      "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n"
      "tuning: {seeds: {training: 3}}\n",
      "edited.yaml");
  EXPECT_EQ(edited.tuning.training_seeds, 3);
  EXPECT_EQ(reparse(paper), paper);
}

TEST(PresetsTuning, PartialMapsMergeWithTheDefaults) {
  const Preset p =
      parse(with_tuning("tuning:\n"
                        "  objective: {weights: {tracking_rms: 2}, aggregation: cvar}\n"
                        "  constraints: {max_chatter: 0.02}\n"
                        "  seeds: {validation: 0}\n"
                        "  optimizer: {algorithm: direct-l, max_evaluations: 50}\n"));
  TuningSpec expected;
  expected.objective.weights.tracking_rms = 2.0;
  expected.objective.aggregation = Aggregation::kCvar;
  expected.constraints.max_chatter = 0.02;
  expected.validation_seeds = 0;
  expected.algorithm = Algorithm::kDirectL;
  expected.max_evaluations = 50;
  EXPECT_EQ(p.tuning, expected);
}

TEST(PresetsTuning, TiedAndPerChannelParameters) {
  const Preset p =
      parse(with_tuning("tuning:\n"
                        "  parameters:\n"
                        "    - {name: k1, lower: 0.1, upper: 10}\n"             // tied, log
                        "    - {name: k2, channel: x, lower: 1, upper: 100}\n"  // log
                        "    - {name: k2, channel: psi, lower: 2, upper: 200, scale: linear}\n"  //
                        "    - {name: alpha_c, channel: all, lower: 0.05, upper: 0.95}\n"  // linear
                        "    - {name: eps_o, channel: theta, lower: 0.1, upper: 0.9, scale: log}\n"
                        "    - {name: kp1, channel: all, lower: 0.5, upper: 5}\n"  // log
                        "    - {name: ka2, lower: 1, upper: 8, scale: linear}\n"));
  const std::vector<FreeParameter> expected{
      {Quantity::kK1, std::nullopt, 0.1, 10.0, true},
      {Quantity::kK2, Channel::kX, 1.0, 100.0, true},
      {Quantity::kK2, Channel::kPsi, 2.0, 200.0, false},
      {Quantity::kAlphaC, std::nullopt, 0.05, 0.95, false},
      {Quantity::kEpsO, Channel::kTheta, 0.1, 0.9, true},
      {Quantity::kKp1, std::nullopt, 0.5, 5.0, true},
      {Quantity::kKa2, std::nullopt, 1.0, 8.0, false},
  };
  EXPECT_EQ(p.tuning.parameters, expected);
  // The rest of the section keeps its defaults.
  TuningSpec rest = p.tuning;
  rest.parameters = tuning::default_parameters();
  EXPECT_EQ(rest, TuningSpec{});
  EXPECT_EQ(reparse(p), p);
  // Channels and scales are written out, a tied one as `all`.
  const std::string text = to_yaml(p);
  EXPECT_NE(text.find("- {name: k1, channel: all, lower: 0.1, upper: 10, scale: log}"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("- {name: k2, channel: psi, lower: 2, upper: 200, scale: linear}"),
            std::string::npos)
      << text;
}

/// A spec with every field away from its default, with values that need all 17 digits.
TuningSpec every_field_spec() {
  TuningSpec s;
  s.parameters = {
      {Quantity::kK1, Channel::kY, 1.0 / 3.0, 1e300, true},
      {Quantity::kK4, std::nullopt, 0.0, 0.1 + 0.2, false},
      {Quantity::kAlphaO, Channel::kPhi, 0.125, 1.0, false},
      {Quantity::kEpsC, Channel::kZ, std::numeric_limits<double>::denorm_min(), 0.5, true},
      {Quantity::kKa1, std::nullopt, 0.5, 50.0, true},
  };
  s.objective.weights = {.position_rms = 0.5,
                         .position_max = 0.25,
                         .velocity_rms = 1.0 / 7.0,
                         .settling_time = 1e-3,
                         .chatter = 2.0,
                         .uncertainty_rms = 0.0,
                         .tracking_rms = 3.0,
                         .control_effort = 1e-9};
  s.objective.aggregation = Aggregation::kMeanPlusKStd;
  s.objective.k = 2.5;
  s.objective.cvar_alpha = 0.1;
  s.constraints.warnings = false;
  s.constraints.ignore = {"corrector.filtering", "observer.", "null", "a: b", "#x", "true", "1"};
  s.constraints.min_corrector_damping = 0.7;
  s.constraints.min_observer_damping = 0.0;
  s.constraints.max_corrector_bandwidth = 1.0 / 3.0;
  s.constraints.max_observer_bandwidth = 1e6;
  s.constraints.max_chatter = 0.02;
  s.training_seeds = 3;
  s.validation_seeds = 0;
  s.base_seed = std::numeric_limits<std::uint64_t>::max();
  s.decoupled = false;
  s.algorithm = Algorithm::kMlsl;
  s.local_algorithm = Algorithm::kBobyqa;
  s.max_evaluations = 12345;
  s.max_time_s = 0.1 + 0.7;
  s.ftol_rel = 0.0;
  s.xtol_rel = 1e-12;
  s.starts = 7;
  s.objective.flight_weights = {.position_rms = 2.0,
                                .position_max = 0.0,
                                .velocity_rms = 0.0,
                                .settling_time = 0.0,
                                .chatter = 0.0,
                                .uncertainty_rms = 0.2,
                                .tracking_rms = 0.5,
                                .control_effort = 1e-3};
  s.scenario_aggregation = tuning::ScenarioAggregation::kWorst;
  s.training_scenarios = std::vector<tuning::ScenarioRef>{
      {"gps-large-error", {{"velocity_sensor.bias", -0.005}, {"initial_state.x1_m", 0.25}}},
      {"paper-uncertainty", {}},
      {(kSourceDir / "presets" / "scenarios" / "step.yaml").string(), {}}};
  s.validation_scenarios = std::vector<tuning::ScenarioRef>{};  // none, rather than the default
  return s;
}

TEST(PresetsTuning, EveryFieldAwayFromItsDefaultRoundTrips) {
  Preset p = load_preset("paper");
  p.tuning = every_field_spec();
  std::string why;
  ASSERT_TRUE(p.tuning.is_valid(&why)) << why;
  // Every field differs from the default (the equality below would not notice one left out).
  const TuningSpec d;
  const TuningSpec& s = p.tuning;
  EXPECT_NE(s.parameters, d.parameters);
  EXPECT_NE(s.objective.aggregation, d.objective.aggregation);
  EXPECT_NE(s.objective.k, d.objective.k);
  EXPECT_NE(s.objective.cvar_alpha, d.objective.cvar_alpha);
  EXPECT_NE(s.constraints.warnings, d.constraints.warnings);
  EXPECT_NE(s.constraints.ignore, d.constraints.ignore);
  EXPECT_NE(s.training_seeds, d.training_seeds);
  EXPECT_NE(s.validation_seeds, d.validation_seeds);
  EXPECT_NE(s.base_seed, d.base_seed);
  EXPECT_NE(s.decoupled, d.decoupled);
  EXPECT_NE(s.algorithm, d.algorithm);
  EXPECT_NE(s.local_algorithm, d.local_algorithm);
  EXPECT_NE(s.max_evaluations, d.max_evaluations);
  EXPECT_NE(s.max_time_s, d.max_time_s);
  EXPECT_NE(s.ftol_rel, d.ftol_rel);
  EXPECT_NE(s.xtol_rel, d.xtol_rel);
  EXPECT_NE(s.starts, d.starts);
  EXPECT_NE(s.objective.flight_weights, d.objective.flight_weights);
  EXPECT_NE(s.scenario_aggregation, d.scenario_aggregation);
  EXPECT_NE(s.training_scenarios, d.training_scenarios);
  EXPECT_NE(s.validation_scenarios, d.validation_scenarios);

  const std::string text = to_yaml(p);
  const Preset back = parse_preset(text, "written.yaml");
  EXPECT_EQ(back.tuning, p.tuning) << text;
  EXPECT_EQ(back, p);
  // And once more: the written text is a fixed point.
  EXPECT_EQ(to_yaml(back), text);

  // Each limit null in turn.
  for (auto member :
       {&tuning::Constraints::min_corrector_damping, &tuning::Constraints::min_observer_damping,
        &tuning::Constraints::max_corrector_bandwidth, &tuning::Constraints::max_observer_bandwidth,
        &tuning::Constraints::max_chatter}) {
    Preset q = p;
    q.tuning.constraints.*member = std::nullopt;
    EXPECT_EQ(reparse(q), q);
  }
  // Every aggregation and algorithm.
  for (Aggregation a :
       {Aggregation::kMean, Aggregation::kWorst, Aggregation::kMeanPlusKStd, Aggregation::kCvar}) {
    Preset q = p;
    q.tuning.objective.aggregation = a;
    EXPECT_EQ(reparse(q), q) << tuning::to_string(a);
  }
  for (Algorithm a : {Algorithm::kCobyla, Algorithm::kBobyqa, Algorithm::kSbplx,
                      Algorithm::kNelderMead, Algorithm::kDirectL, Algorithm::kCrs2,
                      Algorithm::kIsres, Algorithm::kEsch, Algorithm::kMlsl, Algorithm::kAuglag}) {
    Preset q = p;
    q.tuning.algorithm = a;
    EXPECT_EQ(reparse(q), q) << tuning::to_string(a);
  }
}

TEST(PresetsTuning, WrittenSectionHasEveryField) {
  const std::string text = to_yaml(load_preset("paper"));
  for (const char* key :
       {"tuning:",
        "  parameters:",
        "  objective:",
        "    weights:",
        "      position_rms: 1",
        "      uncertainty_rms: 0.1",
        "    aggregation: mean",
        "    k: 1",
        "    cvar_alpha: 0.25",
        "  constraints:",
        "    warnings: true",
        "    ignore: []",
        "    min_corrector_damping: ~",
        "    max_chatter: ~",
        "  seeds:",
        "    training: 8",
        "    validation: 8",
        "    base: 1",
        "  scenarios:",
        "    aggregation: mean",
        "    training: ~",
        "    validation: ~",
        "    flight_weights:",
        "      tracking_rms: 1",
        "  decoupled: true",
        "  optimizer:",
        "    algorithm: sbplx",
        "    local_algorithm: sbplx",
        "    max_evaluations: 300",
        "    max_time_s: 0",
        "    ftol_rel: 1e-04",
        "    starts: 1",
        "    - {name: k1, channel: all, lower: 0.01, upper: 1000, scale: log}",
        "    - {name: eps_o, channel: all, lower: 0.05, upper: 0.99, scale: linear}"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << "\n" << text;
  }
  // The section comes before the (long) scenario.
  EXPECT_LT(text.find("\ntuning:"), text.find("\nscenario:"));
}

TEST(PresetsTuning, ScenarioListEntriesAreLoadedAndAFileIsKeptByItsAbsolutePath) {
  const fs::path dir = fs::temp_directory_path() / ("decotune-lists-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string step = to_yaml(load_scenario("step"));
  { std::ofstream(dir / "mine.yaml") << step; }
  const Preset p = parse_preset(with_tuning("tuning:\n"
                                            "  scenarios:\n"
                                            "    aggregation: worst\n"
                                            "    training:\n"
                                            "      - mine.yaml\n"
                                            "      - {scenario: gps-large-error, set: "
                                            "{velocity_sensor.bias: 0}}\n"
                                            "    validation: [paper-flight]\n"),
                                (dir / "p.yaml").string());
  ASSERT_TRUE(p.tuning.training_scenarios);
  const std::vector<tuning::ScenarioRef>& t = *p.tuning.training_scenarios;
  ASSERT_EQ(t.size(), 2u);
  // Relative to the preset's folder, as a scenario base is, and kept absolute: the tuned preset
  // written into another folder still finds it.
  EXPECT_EQ(t[0].scenario, fs::absolute(dir / "mine.yaml").lexically_normal().string());
  EXPECT_EQ(t[1].scenario, "gps-large-error");
  ASSERT_EQ(t[1].set.size(), 1u);
  EXPECT_EQ(t[1].set[0], (std::pair<std::string, double>{"velocity_sensor.bias", 0.0}));
  EXPECT_EQ(p.tuning.scenario_aggregation, tuning::ScenarioAggregation::kWorst);
  EXPECT_EQ(reparse(p).tuning, p.tuning);

  // What the tuner is given: the number fixed and no longer drawn, and a name that says so.
  const ListedScenario fixed = load_listed_scenario(t[1]);
  EXPECT_EQ(fixed.name, "gps-large-error (velocity_sensor.bias = 0)");
  const auto& s = std::get<DoubleIntegratorScenario>(fixed.scenario);
  EXPECT_EQ(s.velocity_sensor.bias, 0.0);
  for (const UncertainNumber& u : s.uncertain) EXPECT_NE(u.path, "velocity_sensor.bias");
  EXPECT_EQ(load_listed_scenario(t[0]).scenario, load_scenario("step"));
  // A spec built in code is checked where it is loaded.
  try {
    (void)load_listed_scenario({"gps-large-error", {{"velocity_sensor.bais", 0.0}}});
    ADD_FAILURE() << "accepted";
  } catch (const PresetError& e) {
    EXPECT_EQ(e.field(), "set.velocity_sensor.bais");
  }
  fs::remove_all(dir);
}

TEST(PresetsTuning, TheDefaultListsGiveTheFlightSomethingToEstimateAndCheckTheOtherPlant) {
  const TuningSpec spec;
  const auto names = [](const std::vector<tuning::ScenarioRef>& refs) {
    std::vector<std::string> out;
    for (const tuning::ScenarioRef& r : refs) out.push_back(r.scenario);
    return out;
  };
  using V = std::vector<std::string>;
  const Scenario gps = load_scenario("gps-large-error");
  const Scenario flight = load_scenario("paper-flight");
  const Scenario with_delta = load_scenario("paper-uncertainty");
  EXPECT_EQ(names(training_scenarios(spec, gps)), V{});
  EXPECT_EQ(names(validation_scenarios(spec, gps)), V{"paper-flight"});
  // paper-flight has no Delta: an observer tuned on it alone scores best estimating nothing.
  EXPECT_EQ(names(training_scenarios(spec, flight)), V{"paper-uncertainty"});
  EXPECT_EQ(names(validation_scenarios(spec, flight)), V{"gps-large-error"});
  EXPECT_EQ(names(training_scenarios(spec, with_delta)), V{});
  EXPECT_EQ(names(validation_scenarios(spec, with_delta)), (V{"gps-large-error", "paper-flight"}));
  // The spec's own lists, even empty, replace the defaults.
  TuningSpec none;
  none.training_scenarios = std::vector<tuning::ScenarioRef>{};
  none.validation_scenarios = std::vector<tuning::ScenarioRef>{};
  EXPECT_EQ(names(training_scenarios(none, flight)), V{});
  EXPECT_EQ(names(validation_scenarios(none, gps)), V{});
}

TEST(PresetsTuning, ControlGainChannelIsWrittenAsAll) {
  // The channel of a control gain is ignored; it is written as the tied value it reads as.
  Preset p = parse(kMinimal);
  p.tuning.parameters = {{Quantity::kKp2, Channel::kZ, 1.0, 10.0, true}};
  const Preset back = reparse(p);
  ASSERT_EQ(back.tuning.parameters.size(), 1u);
  EXPECT_EQ(back.tuning.parameters[0],
            (FreeParameter{Quantity::kKp2, std::nullopt, 1.0, 10.0, true}));
}

// ---------------------------------------------------------------------------------------------
// Bad input

struct BadInput {
  const char* name;
  std::string tuning;       ///< the section, from line 7
  std::string field;        ///< e.field()
  std::string expectation;  ///< a part of what() after the field
  int line;
};

std::vector<BadInput> bad_inputs() {
  const std::string params = "tuning:\n  parameters:\n";  // entries from line 9
  return {
      // Keys and types.
      {"unknown_key", "tuning:\n  optimiser: {starts: 2}\n", "tuning.optimiser",
       "expected one of the tuning fields (parameters, objective, constraints, seeds, scenarios, "
       "decoupled, "
       "optimizer), got 'optimiser' (did you mean 'optimizer'?)",
       8},
      {"unknown_nested_key", "tuning:\n  seeds: {training: 2, validaton: 3}\n",
       "tuning.seeds.validaton", "got 'validaton' (did you mean 'validation'?)", 8},
      {"unknown_weight", "tuning:\n  objective:\n    weights: {position_rsm: 1}\n",
       "tuning.objective.weights.position_rsm", "(did you mean 'position_rms'?)", 9},
      {"tuning_not_a_map", "tuning: [1]\n", "tuning", "expected a map of tuning fields", 7},
      {"unknown_parameter_name", params + "    - {name: alpah_c, lower: 0.1, upper: 0.9}\n",
       "tuning.parameters[0].name",
       "expected a tunable quantity (k1, k2, alpha_c, eps_c, k3, k4, alpha_o, eps_o, kp1, kp2, "
       "ka1, ka2), got 'alpah_c' (did you mean 'alpha_c'?)",
       9},
      {"unknown_parameter_key", params + "    - {name: k1, lower: 1, upper: 2, scal: log}\n",
       "tuning.parameters[0].scal", "(did you mean 'scale'?)", 9},
      {"missing_name", params + "    - {lower: 1, upper: 2}\n", "tuning.parameters[0].name",
       "got no value (the field is required)", 9},
      {"missing_upper", params + "    - {name: k1, lower: 1}\n", "tuning.parameters[0].upper",
       "got no value (the field is required)", 9},
      {"parameter_not_a_map", params + "    - k1\n", "tuning.parameters[0]",
       "expected a map of free parameter fields (name, channel, lower, upper, scale), got 'k1'", 9},
      {"parameters_not_a_list", "tuning:\n  parameters: {name: k1}\n", "tuning.parameters",
       "expected a list of free parameters, got a map", 8},
      {"empty_parameters", "tuning:\n  parameters: []\n", "tuning.parameters",
       "expected a list of free parameters, at least one, got an empty list", 8},
      {"channel_w", params + "    - {name: k1, channel: w, lower: 1, upper: 2}\n",
       "tuning.parameters[0].channel",
       "expected a channel (all, x, y, z, psi, theta, phi), got 'w'", 9},
      {"control_gain_on_a_channel", params + "    - {name: kp1, channel: x, lower: 1, upper: 2}\n",
       "tuning.parameters[0].channel",
       "expected all (kp1 is a control gain, one value for the whole vehicle), got 'x'", 9},
      {"scale_logg", params + "    - {name: k1, lower: 1, upper: 2, scale: logg}\n",
       "tuning.parameters[0].scale",
       "expected a scale (linear, log), got 'logg' (did you mean 'log'?)", 9},
      {"lower_not_below_upper",
       params + "    - {name: k1, lower: 0.1, upper: 10}\n"
                "    - {name: k2, lower: 5, upper: 5}\n",
       "tuning.parameters[1].upper", "expected a number > lower (5), got '5'", 10},
      {"lower_above_upper", params + "    - {name: alpha_c,\n       upper: 0.2, lower: 0.3}\n",
       "tuning.parameters[0].upper", "expected a number > lower (0.3), got '0.2'", 10},
      {"log_scale_lower_zero", params + "    - {name: k3, lower: 0, upper: 10}\n",
       "tuning.parameters[0].lower",
       "expected a number > 0 (k3 is searched on a log scale unless scale: linear), got '0'", 9},
      {"explicit_log_scale_lower_negative",
       params + "    - {name: alpha_o, lower: -0.5, upper: 0.5, scale: log}\n",
       "tuning.parameters[0].lower", "expected a number > 0 (the scale is log), got '-0.5'", 9},
      {"bound_nan", params + "    - {name: k1, lower: .nan, upper: 2}\n",
       "tuning.parameters[0].lower", "expected a finite number, got '.nan'", 9},
      {"bound_inf", params + "    - {name: k1, lower: 1, upper: .inf}\n",
       "tuning.parameters[0].upper", "expected a finite number, got '.inf'", 9},
      {"bound_quoted", params + "    - {name: k1, lower: 1, upper: \"2\"}\n",
       "tuning.parameters[0].upper", "got '2' (a quoted string)", 9},
      {"duplicate_parameter",
       params + "    - {name: k1, lower: 1, upper: 2}\n"
                "    - {name: k2, channel: x, lower: 1, upper: 2}\n"
                "    - {name: k1, channel: z, lower: 1, upper: 2}\n",
       "tuning.parameters[2]",
       "expected each quantity at most once per channel (a tied one, channel all, is on every "
       "channel), got k1 on z after k1 on all (parameters[0], line 9)",
       11},
      {"aggregation_avg", "tuning:\n  objective:\n    aggregation: avg\n",
       "tuning.objective.aggregation",
       "expected an aggregation (mean, worst, mean-plus-k-std, cvar), got 'avg'", 9},
      {"algorithm_bobyq", "tuning:\n  optimizer: {algorithm: bobyq}\n",
       "tuning.optimizer.algorithm",
       "expected an algorithm (cobyla, bobyqa, sbplx, nelder-mead, direct-l, crs2, isres, esch, "
       "mlsl, auglag), got 'bobyq' (did you mean 'bobyqa'?)",
       8},
      {"training_seeds_zero", "tuning:\n  seeds: {training: 0}\n", "tuning.seeds.training",
       "expected an integer in [1, 100000], got '0'", 8},
      {"training_seeds_fraction", "tuning:\n  seeds: {training: 2.5}\n", "tuning.seeds.training",
       "expected an integer in [1, 100000], got '2.5'", 8},
      {"training_seeds_huge", "tuning:\n  seeds: {training: 99999999999}\n",
       "tuning.seeds.training", "expected an integer in [1, 100000], got '99999999999'", 8},
      {"validation_seeds_negative", "tuning:\n  seeds: {validation: -1}\n",
       "tuning.seeds.validation", "expected an integer in [0, 100000], got '-1'", 8},
      {"base_seed_negative", "tuning:\n  seeds:\n    base: -1\n", "tuning.seeds.base",
       "expected an integer in [0, 18446744073709551615], got '-1'", 9},
      {"base_seed_too_large", "tuning:\n  seeds:\n    base: 18446744073709551616\n",
       "tuning.seeds.base", "expected an integer in [0, 18446744073709551615]", 9},
      {"cvar_alpha_1_5", "tuning:\n  objective: {cvar_alpha: 1.5}\n", "tuning.objective.cvar_alpha",
       "expected a number in (0, 1], got '1.5'", 8},
      {"cvar_alpha_zero", "tuning:\n  objective: {cvar_alpha: 0}\n", "tuning.objective.cvar_alpha",
       "expected a number in (0, 1], got '0'", 8},
      {"k_negative", "tuning:\n  objective: {k: -1}\n", "tuning.objective.k",
       "expected a finite number >= 0, got '-1'", 8},
      {"weight_nan", "tuning:\n  objective:\n    weights: {chatter: .NaN}\n",
       "tuning.objective.weights.chatter", "expected a finite number >= 0, got '.NaN'", 9},
      {"warnings_yes", "tuning:\n  constraints: {warnings: yes}\n", "tuning.constraints.warnings",
       "expected true or false, got 'yes'", 8},
      {"warnings_quoted", "tuning:\n  constraints: {warnings: \"true\"}\n",
       "tuning.constraints.warnings", "expected true or false, got 'true' (a quoted string)", 8},
      {"decoupled_number", "tuning:\n  decoupled: 1\n", "tuning.decoupled",
       "expected true or false, got '1'", 8},
      {"ignore_not_a_list", "tuning:\n  constraints: {ignore: corrector.filtering}\n",
       "tuning.constraints.ignore",
       "expected a list of rule id prefixes, got 'corrector.filtering'", 8},
      {"ignore_empty_entry", "tuning:\n  constraints:\n    ignore: [corrector., \"\"]\n",
       "tuning.constraints.ignore[1]", "expected a rule id prefix", 9},
      {"ignore_map_entry", "tuning:\n  constraints:\n    ignore: [{a: 1}]\n",
       "tuning.constraints.ignore[0]", "expected a rule id prefix", 9},
      {"limit_negative", "tuning:\n  constraints: {max_observer_bandwidth: -3}\n",
       "tuning.constraints.max_observer_bandwidth", "expected a finite number >= 0, got '-3'", 8},
      {"limit_string", "tuning:\n  constraints: {min_corrector_damping: none}\n",
       "tuning.constraints.min_corrector_damping", "expected a finite number >= 0, got 'none'", 8},
      {"max_evaluations_zero", "tuning:\n  optimizer: {max_evaluations: 0}\n",
       "tuning.optimizer.max_evaluations", "expected an integer >= 1, got '0'", 8},
      {"starts_zero", "tuning:\n  optimizer:\n    starts: 0\n", "tuning.optimizer.starts",
       "expected an integer >= 1, got '0'", 9},
      {"max_time_negative", "tuning:\n  optimizer: {max_time_s: -1}\n",
       "tuning.optimizer.max_time_s", "expected a finite number >= 0, got '-1'", 8},

      // What TuningSpec::is_valid refuses, at the field it names.
      {"alpha_upper_above_one", params + "    - {name: alpha_c, lower: 0.1, upper: 1.5}\n",
       "tuning.parameters[0].upper",
       "expected a tuning spec the tuner accepts, got one it refuses (parameters[0].upper must be "
       "<= 1 (alpha_c))",
       9},
      {"linear_gain_below_zero",
       params + "    - {name: k1, lower: 1, upper: 2}\n"
                "    - {name: k2, lower: -1, upper: 2, scale: linear}\n",
       "tuning.parameters[1].lower", "refuses (parameters[1].lower must be >= 0 (k2 is a gain))",
       10},
      {"eps_lower_zero", params + "    - {name: eps_c, lower: 0, upper: 0.5}\n",
       "tuning.parameters[0].lower", "refuses (parameters[0].lower must be > 0 (eps_c))", 9},
      {"global_local_algorithm",
       "tuning:\n  optimizer:\n    algorithm: mlsl\n    local_algorithm: direct-l\n",
       "tuning.optimizer.local_algorithm", "refuses (local_algorithm must be a local algorithm",
       10},
      {"flight_weights_all_zero",
       "tuning:\n  objective:\n    flight_weights: {position_rms: 0, tracking_rms: 0, "
       "uncertainty_rms: 0}\n",
       "tuning.objective.flight_weights",
       "refuses (objective.flight_weights: at least one weight must be > 0)", 9},
      {"scenario_aggregation_unknown", "tuning:\n  scenarios: {aggregation: max}\n",
       "tuning.scenarios.aggregation", "expected an aggregation over scenarios (mean, worst)", 8},
      {"scenario_lists_unknown_key", "tuning:\n  scenarios: {trainig: []}\n",
       "tuning.scenarios.trainig", "expected one of the scenario list fields", 8},
      {"training_not_a_list", "tuning:\n  scenarios: {training: paper-flight}\n",
       "tuning.scenarios.training", "expected a list of scenarios, got 'paper-flight'", 8},
      {"training_unknown_scenario", "tuning:\n  scenarios:\n    training: [gps-large-eror]\n",
       "tuning.scenarios.training[0]", "expected a built-in scenario name", 9},
      {"validation_entry_without_scenario",
       "tuning:\n  scenarios:\n    validation: [{set: {vehicle.m: 2}}]\n",
       "tuning.scenarios.validation[0].scenario",
       "expected a scenario (a built-in name or a file), got no value (the field is required)", 9},
      {"set_path_unknown",
       "tuning:\n  scenarios:\n    training:\n"
       "      - {scenario: gps-large-error, set: {velocity_sensor.bais: 0}}\n",
       "tuning.scenarios.training[0].set.velocity_sensor.bais",
       "expected the field path of a number the scenario may hold as a distribution", 10},
      {"set_value_the_field_cannot_hold",
       "tuning:\n  scenarios:\n    validation:\n"
       "      - {scenario: paper-flight, set: {vehicle.m: -2}}\n",
       "tuning.scenarios.validation[0].set.vehicle.m", "expected a value", 10},
      {"set_not_a_number",
       "tuning:\n  scenarios:\n    validation:\n"
       "      - {scenario: paper-flight, set: {vehicle.m: heavy}}\n",
       "tuning.scenarios.validation[0].set.vehicle.m", "expected a finite number", 10},
      {"every_weight_zero",
       "tuning:\n  objective:\n    weights: {position_rms: 0, uncertainty_rms: 0}\n",
       "tuning.objective.weights", "refuses (objective.weights: at least one weight must be > 0)",
       9},
  };
}

TEST(PresetsTuning, BadInputIsRefusedWithFieldExpectationAndLine) {
  for (const BadInput& bad : bad_inputs()) {
    SCOPED_TRACE(bad.name);
    try {
      (void)parse(with_tuning(bad.tuning));
      ADD_FAILURE() << "accepted";
    } catch (const PresetError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), "test.yaml");
      EXPECT_EQ(e.field(), bad.field) << what;
      EXPECT_EQ(e.line(), bad.line) << what;
      EXPECT_GT(e.column(), 0) << what;
      const std::string head = "test.yaml:" + std::to_string(e.line()) + ":" +
                               std::to_string(e.column()) + ": " + bad.field + ": expected ";
      EXPECT_EQ(what.rfind(head, 0), 0u) << what;
      EXPECT_NE(what.find(bad.expectation), std::string::npos) << what;
    }
  }
}

TEST(PresetsTuning, MessagesPointAtTheValue) {
  const auto message = [](const std::string& tuning) -> std::string {
    try {
      (void)parse(with_tuning(tuning));
    } catch (const PresetError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(message("tuning:\n  parameters:\n    - {name: k1, lower: 1, upper: 2, scale: logg}\n"),
            "test.yaml:9:45: tuning.parameters[0].scale: expected a scale (linear, log), got "
            "'logg' (did you mean 'log'?)");
  // is_valid's field, at its own value rather than at the section.
  EXPECT_EQ(message("tuning:\n  parameters:\n    - {name: alpha_o, lower: 0.5,\n"
                    "       upper: 2}\n"),
            "test.yaml:10:15: tuning.parameters[0].upper: expected a tuning spec the tuner "
            "accepts, got one it refuses (parameters[0].upper must be <= 1 (alpha_o))");
}

}  // namespace
}  // namespace decotune::presets
