// decotune df, analyze and check: pinned JSON fields and exit codes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;

using Result = test_support::CliRun;

Result cli(std::vector<std::string> args) { return test_support::run_cli(std::move(args)); }

TEST(CliDf, JsonHasThePinnedFields) {
  const Result r = cli({"df", "--alpha", "0", "--amplitude", "2", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["alpha"], 0.0);
  EXPECT_EQ(doc["amplitude"], 2.0);
  EXPECT_NEAR(doc["Omega"].get<double>(), 4 / std::numbers::pi, 1e-15);
  EXPECT_NEAR(doc["gain"].get<double>(), 4 / std::numbers::pi / 2, 1e-15);
}

TEST(CliDf, BadValuesAreUsageErrors) {
  EXPECT_EQ(cli({"df", "--alpha", "1.5", "--amplitude", "1"}).code, kExitBadInput);
  EXPECT_EQ(cli({"df", "--alpha", "0.5", "--amplitude", "0"}).code, kExitBadInput);
  EXPECT_EQ(cli({"df", "--alpha", "nan", "--amplitude", "1"}).code, kExitBadInput);
  EXPECT_EQ(cli({"df", "--amplitude", "1"}).code, kExitBadInput);
}

// analyze --verify --json: every quantity with its prediction and measurement, agreeing for the
// paper's set; the rules carry where their values come from; without --verify there is no
// verification and the corrector's operating point is there either way.
TEST(CliAnalyze, VerifyPutsEveryPredictionBesideItsMeasurement) {
  const Result r = cli({"analyze", "--preset", "paper", "--verify", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const auto& v = doc["verification"];
  EXPECT_EQ(v["scenario"], "gps-large-error");
  EXPECT_EQ(v["seeds"], 8);
  ASSERT_GT(v["quantities"].size(), 15u);
  for (const auto& q : v["quantities"]) {
    for (const char* key :
         {"id", "unit", "predicted", "measured", "tolerance", "agrees", "model", "measurement"}) {
      EXPECT_TRUE(q.contains(key)) << key;
    }
    ASSERT_TRUE(q["measured"].is_number()) << q["id"];
    ASSERT_TRUE(q["predicted"].is_number()) << q["id"];
    EXPECT_TRUE(q["agrees"].get<bool>()) << q.dump();
  }
  EXPECT_EQ(doc["corrector"]["operating_point"]["regime"], "pinned");
  for (const auto& rule : doc["rules"]) {
    const std::string source = rule["source"];
    EXPECT_TRUE(source == "closed form" || source == "predicted" || source == "simulated")
        << rule["id"] << ": " << source;
  }
  const Result plain = cli({"analyze", "--preset", "paper", "--json"});
  ASSERT_EQ(plain.code, kExitOk) << plain.err;
  const auto p = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(p.contains("verification"));
  EXPECT_EQ(p["corrector"]["operating_point"], doc["corrector"]["operating_point"]);
  // The human-readable form prints the same table.
  const Result text = cli({"analyze", "--preset", "paper", "--verify"});
  ASSERT_EQ(text.code, kExitOk) << text.err;
  EXPECT_NE(text.out.find("corrector.position_noise_rms"), std::string::npos) << text.out;
  EXPECT_EQ(text.out.find(" NO "), std::string::npos) << text.out;
}

TEST(CliAnalyze, JsonHasThePinnedFieldsBodeAndMaps) {
  const Result r = cli({"analyze", "--preset", "paper", "--amplitude", "0.5", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  for (const char* part : {"corrector", "observer"}) {
    EXPECT_GT(doc[part]["omega_n"].get<double>(), 0.0) << part;
    EXPECT_GT(doc[part]["zeta"].get<double>(), 0.0) << part;
    EXPECT_EQ(doc[part]["amplitude"], 0.5) << part;
  }
  const auto& bode = doc["bode"];
  EXPECT_EQ(bode["frequency_rad_s"].size(), 500u);
  for (const char* path : {"y1_to_xh1", "y2_to_xh1", "sigma_to_xh4", "n2_to_xh4"}) {
    EXPECT_EQ(bode[path]["magnitude_db"].size(), 500u) << path;
    EXPECT_EQ(bode[path]["phase_deg"].size(), 500u) << path;
  }
  EXPECT_EQ(doc["maps"]["amplitude"].size(), 200u);
  EXPECT_EQ(doc["maps"]["alpha"].size(), 50u);
  EXPECT_EQ(doc["maps"]["corrector_omega_n"].size(), 50u);
  EXPECT_EQ(doc["maps"]["corrector_omega_n"][0].size(), 200u);
}

// The Bode grid reaches well below the slowest pole: the paper's corrector (zeta = 15.5) has
// its GPS path's -3 dB point at 0.047 rad/s, far below its natural frequency.
TEST(CliAnalyze, BodeGridSpansTheSlowestPole) {
  const Result r = cli({"analyze", "--preset", "paper", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  const double bandwidth = doc["corrector"]["bandwidth_rad_s"];
  EXPECT_LT(doc["bode"]["frequency_rad_s"][0].get<double>(), 0.1 * bandwidth);
  EXPECT_GT(doc["bode"]["y1_to_xh1"]["magnitude_db"][0].get<double>(), -0.01);
}

TEST(CliDf, OverflowingGainIsBadInputNamingTheFlag) {
  const Result r = cli({"df", "--alpha", "0", "--amplitude", "1e-320", "--json"});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("--amplitude"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
}

TEST(CliAnalyze, UnknownChannelAndBadAmplitudeAreUsageErrors) {
  const Result channel = cli({"analyze", "--channel", "w"});
  EXPECT_EQ(channel.code, kExitBadInput);
  EXPECT_NE(channel.err.find("--channel"), std::string::npos) << channel.err;
  const Result amplitude = cli({"analyze", "--amplitude", "-1"});
  EXPECT_EQ(amplitude.code, kExitBadInput);
  EXPECT_NE(amplitude.err.find("--amplitude"), std::string::npos) << amplitude.err;
  EXPECT_EQ(cli({"analyze", "--preset", "nonexistent.yaml"}).code, kExitBadInput);
}

TEST(CliCheck, JsonHasThePinnedFieldsAndRuleIds) {
  const Result r = cli({"check", "--preset", "paper", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;  // the paper's set fails warnings only
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_TRUE(doc["passed"].get<bool>());
  std::vector<std::string> ids;
  for (const auto& rule : doc["rules"]) {
    for (const char* key : {"id", "passed", "value", "threshold", "equation", "severity"}) {
      EXPECT_TRUE(rule.contains(key)) << key;
    }
    ids.push_back(rule["id"]);
  }
  for (const char* id : {"corrector.hurwitz", "corrector.no_oscillation", "observer.hurwitz",
                         "observer.no_oscillation"}) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), id), ids.end()) << id;
  }
}

// The paper preset's scenario (gps-large-error) is channel x, in m: its three scenario rules are
// evaluated on x, y, z only; psi, theta, phi are listed under scenario_rules_left_out with the
// reason, the text prints one line saying so, and the rule list loses 3 rules on each of them.
TEST(CliCheck, ScenarioRulesAreLeftOutOnChannelsOfTheOtherKind) {
  const Result r = cli({"check", "--preset", "paper", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["rules"].size(), 6u * 21u - 3u * 3u);
  for (const auto& rule : doc["rules"]) {
    if (rule["id"] == "corrector.sensing_error" || rule["id"] == "corrector.filtering" ||
        rule["id"] == "observer.filtering") {
      EXPECT_TRUE(rule["channel"] == "x" || rule["channel"] == "y" || rule["channel"] == "z")
          << rule.dump();
    }
  }
  const auto& left = doc["scenario_rules_left_out"];
  ASSERT_EQ(left.size(), 3u);
  const char* angles[] = {"psi", "theta", "phi"};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(left[i]["channel"], angles[i]);
    EXPECT_EQ(left[i]["rules"],
              nlohmann::json::array(
                  {"corrector.sensing_error", "corrector.filtering", "observer.filtering"}));
    EXPECT_EQ(left[i]["reason"],
              "the scenario's channel x is in m, channel " + std::string(angles[i]) + " in rad");
  }
  const Result text = cli({"check", "--preset", "paper"});
  EXPECT_NE(text.out.find("  channel x y z:\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  channel psi theta phi:\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  not evaluated on channel psi theta phi: corrector.sensing_error, "
                          "corrector.filtering, observer.filtering (scenario 'gps-large-error' "
                          "is channel x, in m; these channels are in rad; for them run decotune "
                          "check --scenario FILE whose channel: is psi, theta or phi)\n"),
            std::string::npos)
      << text.out;
  // A scenario on an attitude channel: check evaluates its rules on psi, theta, phi and leaves
  // x, y, z out; analyze analyses its channel by default, with its rules.
  const fs::path theta = fs::temp_directory_path() / "decotune-check-theta-scenario.yaml";
  {
    std::ifstream in(fs::path(DECOTUNE_SOURCE_DIR) / "presets/scenarios/gps-large-error.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string yaml = ss.str();
    const std::size_t at = yaml.find("channel: x");
    ASSERT_NE(at, std::string::npos);
    std::ofstream(theta) << yaml.replace(at, 10, "channel: theta");
  }
  const Result on_theta =
      cli({"check", "--preset", "paper", "--scenario", theta.string(), "--json"});
  const Result analyzed =
      cli({"analyze", "--preset", "paper", "--scenario", theta.string(), "--json"});
  fs::remove(theta);
  ASSERT_EQ(on_theta.code, kExitOk) << on_theta.err;
  const auto tdoc = nlohmann::json::parse(on_theta.out);
  ASSERT_EQ(tdoc["scenario_rules_left_out"].size(), 3u);
  EXPECT_EQ(tdoc["scenario_rules_left_out"][0]["channel"], "x");
  EXPECT_EQ(tdoc["scenario_rules_left_out"][0]["reason"],
            "the scenario's channel theta is in rad, channel x in m");
  ASSERT_EQ(analyzed.code, kExitOk) << analyzed.err;
  const auto adoc = nlohmann::json::parse(analyzed.out);
  EXPECT_EQ(adoc["channel"], "theta");
  bool sensing = false;
  for (const auto& rule : adoc["rules"]) {
    sensing = sensing || (rule["id"] == "corrector.sensing_error" && rule["channel"] == "theta");
  }
  EXPECT_TRUE(sensing) << analyzed.out;
  // analyze on a channel of the other kind than the scenario's is refused (bad_input_test too).
  EXPECT_EQ(cli({"analyze", "--preset", "paper", "--channel", "theta"}).code, kExitBadInput);
}

TEST(CliCheck, StrictFailsOnWarningsAndErrorsFailAlways) {
  // The paper's observer violates k4^2 >= 4 k3 (a warning).
  EXPECT_EQ(cli({"check", "--preset", "paper", "--strict"}).code, kExitNegative);
  const fs::path p = fs::temp_directory_path() / "decotune-check-negative-gain.yaml";
  std::ofstream(p) << "name: zero\n"
                      "estimators:\n"
                      "  corrector: {k1: 0, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
                      "  observer: {k3: 20, k4: 4, alpha_o: 0.6, eps_o: 0.9}\n";
  const Result r = cli({"check", "--preset", p.string()});
  fs::remove(p);
  EXPECT_EQ(r.code, kExitNegative);
  EXPECT_NE(r.out.find("FAIL error   corrector.range.k1"), std::string::npos) << r.out;
}

TEST(CliCheck, TargetAddsTheStepTimeRule) {
  const Result plain = cli({"check", "--preset", "paper", "--json"});
  EXPECT_EQ(plain.out.find("firmware.step_time"), std::string::npos);
  const Result r = cli({"check", "--preset", "paper", "--target", "atmega2560", "--json"});
  // The paper set's semi-implicit scheme does not fit 80 % of 10 ms on the ATmega2560 at worst:
  // an error, so the check fails.
  EXPECT_EQ(r.code, kExitNegative) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_TRUE(doc.contains("target"));
  EXPECT_EQ(doc["target"]["id"], "atmega2560");
  EXPECT_EQ(doc["target"]["schemes"].size(), 3u);
  EXPECT_EQ(doc["target"]["budget_share"], 0.8);
  bool found = false;
  for (const auto& rule : doc["rules"]) {
    if (rule["id"] != "firmware.step_time") continue;
    found = true;
    EXPECT_FALSE(rule["passed"].get<bool>());
    EXPECT_EQ(rule["severity"], "error");
    EXPECT_DOUBLE_EQ(rule["threshold"].get<double>(), 0.8 * 0.01);
  }
  EXPECT_TRUE(found);
  const Result bad = cli({"check", "--preset", "paper", "--target", "avr"});
  EXPECT_EQ(bad.code, kExitBadInput);
  EXPECT_NE(bad.err.find("--target: expected one of atmega2560, cortex-m4f, host"),
            std::string::npos)
      << bad.err;
  for (const char* t : {"cortex-m4f", "host"}) {
    const Result other = cli({"check", "--preset", "paper", "--target", t});
    EXPECT_NE(other.out.find("firmware.step_time"), std::string::npos) << t;
    EXPECT_NE(other.out.find("semi-implicit"), std::string::npos) << t;
  }
}

TEST(CliCheck, FastPowTargetIsTheExportWithDecoFastPowf) {
  // With deco_fast_powf (export --fast-pow) forward Euler's six channels fit 80 % of 10 ms on
  // the ATmega2560 at worst; with avr-libc's powf no scheme does (docs/firmware.md 6.1).
  const Result r =
      cli({"check", "--preset", "paper", "--target", "atmega2560", "--fast-pow", "--json"});
  EXPECT_EQ(r.code, kExitNegative) << r.err;  // the set's own semi-implicit scheme still fails
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_TRUE(doc["target"]["fast_pow"].get<bool>());
  EXPECT_NE(doc["target"]["name"].get<std::string>().find("deco_fast_powf"), std::string::npos);
  const Result plain = cli({"check", "--preset", "paper", "--target", "atmega2560", "--json"});
  const auto plain_doc = nlohmann::json::parse(plain.out);
  EXPECT_FALSE(plain_doc["target"]["fast_pow"].get<bool>());
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& fast = doc["target"]["schemes"][i];
    const auto& slow = plain_doc["target"]["schemes"][i];
    EXPECT_LT(fast["worst_s"].get<double>(), slow["worst_s"].get<double>()) << i;
    if (fast["scheme"] == "forward-euler") {
      EXPECT_TRUE(fast["fits_budget"].get<bool>());
      EXPECT_FALSE(slow["fits_budget"].get<bool>());
    }
  }
  EXPECT_NE(r.out.find("forward-euler fits 80 % of Ts"), std::string::npos);
}

}  // namespace
}  // namespace decotune::cli
