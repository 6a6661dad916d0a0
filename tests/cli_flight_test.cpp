// `decotune simulate` on quadrotor scenarios: the flight's JSON fields, the flags that do not
// apply (exit 2), the trace and plots written whole, determinism, divergence (exit 1).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;

using test_support::CliRun;
using test_support::files_in;
using test_support::read_all;
using test_support::run_cli;
using test_support::TempDir;

/// The paper preset on a short paper-flight: metrics from t = 2 s, so a 5 s run measures.
std::string short_flight_preset(const std::string& base = "paper-flight") {
  return "name: short\n"
         "estimators:\n"
         "  sample_period_s: 0.01\n"
         "  discretisation: semi-implicit\n"
         "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, inv_eps_c: 1.2}\n"
         "  observer: {k3: 20, k4: 4, alpha_o: 0.6, inv_eps_o: 1.1}\n"
         "scenario: {base: " +
         base + ", settle_after_s: 2}\n";
}

TEST(CliFlight, JsonHasTheFlightFields) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset());
  const CliRun r = run_cli({"simulate", "--preset", preset.string(), "--duration", "5", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto doc = nlohmann::json::parse(r.out);  // throws if stdout holds anything else
  EXPECT_EQ(doc["preset"], "short");
  EXPECT_EQ(doc["scenario"], "paper-flight");
  EXPECT_EQ(doc["plant"], "quadrotor");
  EXPECT_EQ(doc["seed"], 1);
  EXPECT_EQ(doc["duration_s"], 5.0);
  EXPECT_EQ(doc["sample_period_s"], 0.01);
  EXPECT_EQ(doc["discretisation"], "semi-implicit");
  EXPECT_EQ(doc["status"], "completed");
  EXPECT_EQ(doc["end_time_s"], 5.0);
  EXPECT_EQ(doc["control_steps"], 501);  // t = 0, 0.01, ..., 5 s
  EXPECT_FALSE(doc.contains("channel"));
  const auto& m = doc["metrics"];
  for (const char* key : {"position_error_rms", "position_error_max", "uncertainty_error_rms",
                          "baseline_position_error_rms", "baseline_position_error_max",
                          "gps_error_rms", "tracking_error_rms", "tracking_error_max"}) {
    ASSERT_TRUE(m.contains(key)) << key;
    EXPECT_TRUE(m[key].is_number()) << key;
  }
  EXPECT_TRUE(m["saturated_steps"].is_number_integer());
  ASSERT_TRUE(m.contains("position_settling_time_s"));
  EXPECT_TRUE(m["position_settling_time_s"].is_number() || m["position_settling_time_s"].is_null());
  EXPECT_EQ(m["samples"], 301);  // t = 2 .. 5 s
  // The corrector rejects the GPS's 10-20 m error even on the ground and in the climb.
  EXPECT_LT(m["position_error_rms"].get<double>(), 1.0);
  EXPECT_GT(m["gps_error_rms"].get<double>(), 5.0);
  for (const char* c : {"x", "y", "z", "psi", "theta", "phi"}) {
    SCOPED_TRACE(c);
    const auto& ch = m["channels"][c];
    for (const char* key : {"estimate_error_rms", "estimate_error_max", "rate_error_rms",
                            "measurement_error_rms", "uncertainty_error_rms"}) {
      EXPECT_TRUE(ch[key].is_number()) << key;
    }
    const bool position = std::string(c).size() == 1;
    EXPECT_EQ(ch.contains("baseline_error_rms"), position);
  }
}

TEST(CliFlight, NoBaselineGivesNullsAndTheTextSaysSo) {
  TempDir dir;
  std::string text = short_flight_preset();
  text.replace(text.find("settle_after_s: 2}"), 18, "settle_after_s: 2, baseline: null}");
  const fs::path preset = dir.write("nokf.yaml", text);
  const CliRun r = run_cli({"simulate", "--preset", preset.string(), "--duration", "3", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto m = nlohmann::json::parse(r.out)["metrics"];
  EXPECT_TRUE(m["baseline_position_error_rms"].is_null());
  EXPECT_TRUE(m["channels"]["x"]["baseline_error_rms"].is_null());
  EXPECT_TRUE(m["position_error_rms"].is_number());
}

TEST(CliFlight, TextOutputHasTheChannelTableAndTheNorms) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset("paper-uncertainty"));
  const CliRun r = run_cli({"simulate", "--preset", preset.string(), "--duration", "3"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  for (const char* part :
       {"scenario 'paper-uncertainty' (quadrotor)", "\n  theta ", "\n  phi ",
        "position error |p_hat - p|", "GPS error |y1 - p|", "Kalman baseline error |p_kf - p|",
        "tracking error |p - p_d|", "|delta_hat_p - delta_p|", "rotor force clamped",
        "position settling time"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  }
}

TEST(CliFlight, SameSeedSameJson) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset("paper-uncertainty"));
  auto run = [&](const char* seed) {
    return run_cli(
        {"simulate", "--preset", preset.string(), "--duration", "4", "--seed", seed, "--json"});
  };
  const CliRun a = run("7"), b = run("7"), c = run("8");
  ASSERT_EQ(a.code, kExitOk) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
}

TEST(CliFlight, ChannelFlagIsRefusedNamingIt) {
  for (const char* channel : {"x", "w"}) {
    const CliRun r = run_cli({"simulate", "--scenario", "paper-flight", "--channel", channel});
    EXPECT_EQ(r.code, kExitBadInput) << channel;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err.rfind("decotune: --channel: expected no --channel", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("paper-flight"), std::string::npos) << r.err;
  }
}

// As for the double integrator: a run that ends before the metrics window opens is refused.
TEST(CliFlight, RunShorterThanTheSettlingWindowIsBadInput) {
  TempDir dir;
  const CliRun r = run_cli({"simulate", "--scenario", "paper-flight", "--duration", "5", "--out",
                            (dir.path() / "o").string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find("settle_after_s (30 s)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o"));
}

TEST(CliFlight, OtherFlagsApply) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset());
  const CliRun r = run_cli({"simulate", "--preset", preset.string(), "--duration", "3",
                            "--sample-period", "0.005", "--discretisation", "rk4", "--json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["sample_period_s"], 0.005);
  EXPECT_EQ(doc["discretisation"], "rk4");
  EXPECT_EQ(doc["control_steps"], 601);
  // The work budget holds for flights too.
  const CliRun big = run_cli({"simulate", "--scenario", "paper-flight", "--duration", "1e8"});
  EXPECT_EQ(big.code, kExitBadInput);
  EXPECT_NE(big.err.find("at most"), std::string::npos) << big.err;
}

TEST(CliFlight, OutWritesTraceMetricsAndPlotsWhole) {
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset("paper-uncertainty"));
  const fs::path out = dir.path() / "new" / "run";
  const CliRun r = run_cli({"simulate", "--preset", preset.string(), "--duration", "3",
                            "--decimation", "10", "--out", out.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  // Exactly these: no temporary file is left beside them.
  EXPECT_EQ(files_in(out), (std::vector<std::string>{"metrics.json", "position_error.svg",
                                                     "trace.csv", "uncertainty_x.svg",
                                                     "uncertainty_y.svg", "uncertainty_z.svg"}));
  std::ifstream csv(out / "trace.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,z_m,vx_m_per_s,vy_m_per_s,vz_m_per_s,psi_rad,theta_rad,"
                         "phi_rad,psi_dot_rad_per_s,theta_dot_rad_per_s,phi_dot_rad_per_s,xd_m,"
                         "yd_m,zd_m,y1_x_m,",
                         0),
            0u)
      << header;
  for (const char* column :
       {",y2_theta_rad_per_s,", ",xh1_z_m,", ",xh2_phi_rad_per_s,", ",delta_hat_x_N,",
        ",delta_hat_psi_N_m,", ",delta_z_N,", ",kf_x_m,kf_y_m,kf_z_m,f1_N,f2_N,f3_N,f4_N"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  EXPECT_EQ(columns, 59);
  int rows = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    ASSERT_EQ(std::count(line.begin(), line.end(), ',') + 1, columns) << line;
    if (rows == 1) {
      EXPECT_EQ(line.rfind("0.1,", 0), 0u) << line;
    }
  }
  EXPECT_EQ(rows, 31);  // 301 control steps in 3 s, every 10th
  const auto metrics = nlohmann::json::parse(std::ifstream(out / "metrics.json"));
  EXPECT_EQ(metrics["plant"], "quadrotor");
  EXPECT_TRUE(metrics["metrics"]["position_error_rms"].is_number());
  for (const char* plot :
       {"position_error.svg", "uncertainty_x.svg", "uncertainty_y.svg", "uncertainty_z.svg"}) {
    const std::string svg = read_all(out / plot);
    EXPECT_EQ(svg.rfind("<", 0), 0u) << plot;
    EXPECT_TRUE(svg.ends_with("</svg>\n")) << plot;
  }
  EXPECT_NE(read_all(out / "position_error.svg").find("Kalman"), std::string::npos);
  EXPECT_NE(read_all(out / "uncertainty_z.svg").find("delta_hat_z"), std::string::npos);
}

// Unstable estimators at their Ts: the flight ran, its verdict is negative (exit 1).
TEST(CliFlight, DivergingFlightExitsOne) {
  TempDir dir;
  const fs::path p = dir.write("unstable.yaml",
                               "name: unstable\n"
                               "estimators:\n"
                               "  sample_period_s: 0.5\n"
                               "  discretisation: forward-euler\n"
                               "  corrector: {k1: 1, k2: 30, alpha_c: 0.1, eps_c: 0.8}\n"
                               "  observer: {k3: 2000, k4: 400, alpha_o: 1, eps_o: 0.01}\n"
                               "scenario: {base: paper-flight, settle_after_s: 0}\n");
  const CliRun r = run_cli({"simulate", "--preset", p.string(), "--duration", "5", "--json"});
  EXPECT_EQ(r.code, kExitNegative) << r.err;
  EXPECT_NE(r.err.find("diverged at t = "), std::string::npos) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["status"], "diverged");
  EXPECT_TRUE(doc.contains("message"));
  const auto& at = doc["diverged_at"];
  ASSERT_TRUE(at.is_object()) << r.out;
  EXPECT_GT(at["step"].get<int>(), 0);
  EXPECT_EQ(at["state"].size(), 30U);  // x .. phi, then x.xh1 .. phi.xh4
  EXPECT_TRUE(at["state"].contains("theta"));
  EXPECT_TRUE(at["state"].contains("z.xh4"));
  EXPECT_NE(r.err.find("control step " + at["step"].dump()), std::string::npos) << r.err;
}

TEST(CliFlight, CheckAndAnalyzeRefuseAQuadrotorScenario) {
  const CliRun check = run_cli({"check", "--scenario", "paper-uncertainty"});
  EXPECT_EQ(check.code, kExitBadInput);
  EXPECT_NE(check.err.find("--scenario: expected a double-integrator scenario"), std::string::npos)
      << check.err;
  TempDir dir;
  const fs::path preset = dir.write("short.yaml", short_flight_preset());
  const CliRun analyze = run_cli({"analyze", "--preset", preset.string()});
  EXPECT_EQ(analyze.code, kExitBadInput);
  EXPECT_NE(analyze.err.find("--preset: expected a preset whose scenario is a double-integrator"),
            std::string::npos)
      << analyze.err;
}

}  // namespace
}  // namespace decotune::cli
