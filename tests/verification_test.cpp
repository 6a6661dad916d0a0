// analyze --verify's library: every prediction beside its measurement on the discrete estimator
// (docs/theory.md 7b). On the paper's set with each discretisation at Ts = 1 and 10 ms, and on
// the main job's tuned set, every quantity that has a prediction agrees with its measurement
// within its stated tolerance; what the models cannot predict says so and is measured.
#include "decotune/analysis/verification.hpp"

#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <variant>

#include "decotune/engine/uncertain.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::analysis {
namespace {

const ChannelEstimators kPaper{{1.0, 30.0, 0.1, 1 / 1.2}, {20.0, 4.0, 0.6, 1 / 1.1}};
// The main job's searched set (`decotune tune --preset paper --scenario gps-large-error`, README,
// on gps-large-error with its uncertain numbers drawn per seed): the observer of its tuned.yaml,
// and the corrector its corrector search ends on (k2 on its upper bound), which the held-out
// check then returns to the paper's as not better beyond the seeds' noise (docs/tuning.md). A
// set far from the paper's in every parameter, so the models are tested away from it.
const ChannelEstimators kTuned{
    {0.013335214321633242, 999.9999999999998, 0.08125, 0.8920833333333333},
    {17.051975743758298, 8.277036342061574, 0.7816075046896849, 0.99}};

DoubleIntegratorScenario gps_large_error() {
  return std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
}

const VerifiedQuantity& quantity(const Verification& v, const std::string& id) {
  for (const VerifiedQuantity& q : v.quantities) {
    if (q.id == id) return q;
  }
  throw std::runtime_error("no quantity " + id);
}

const Rule& rule(const Verification& v, const std::string& id) {
  for (const Rule& r : v.rules) {
    if (r.id == id) return r;
  }
  throw std::runtime_error("no rule " + id);
}

class PaperSet : public ::testing::TestWithParam<std::tuple<Discretisation, double>> {};

TEST_P(PaperSet, EveryReportedPredictionAgreesWithItsMeasurement) {
  const auto [scheme, ts] = GetParam();
  const Verification v =
      verify_channel(kPaper, Channel::kX, scheme, ts, DesignTolerances{}, gps_large_error());
  int predicted = 0;
  for (const VerifiedQuantity& q : v.quantities) {
    ASSERT_TRUE(q.measured) << q.id << ": " << q.measurement;
    if (!q.predicted) {
      EXPECT_FALSE(q.agrees);
      EXPECT_NE(q.model.find("no prediction"), std::string::npos) << q.id << ": " << q.model;
      continue;
    }
    ++predicted;
    ASSERT_TRUE(q.agrees);
    EXPECT_TRUE(*q.agrees) << q.id << ": predicted " << *q.predicted << ", measured "
                           << *q.measured << " (" << q.model << ")";
  }
  // The observer's predictions hold at every scheme; the corrector's only where its step is a
  // contraction (semi-implicit).
  EXPECT_TRUE(quantity(v, "observer.velocity_noise_rms").predicted);
  EXPECT_TRUE(quantity(v, "observer.omega_n").predicted);
  const bool implicit = scheme == Discretisation::kSemiImplicit;
  EXPECT_EQ(quantity(v, "corrector.position_noise_rms").predicted.has_value(), implicit);
  EXPECT_GE(predicted, implicit ? 19 : 9);
  // A rule whose prediction is missing takes the measured value and says so.
  const Rule& filtering = rule(v, "corrector.filtering");
  EXPECT_EQ(filtering.source, implicit ? "predicted" : "measured");
  if (!implicit) {
    EXPECT_DOUBLE_EQ(filtering.value, *quantity(v, "corrector.position_noise_rms").measured);
    EXPECT_NE(filtering.equation.find("measured:"), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    SchemesAndPeriods, PaperSet,
    ::testing::Combine(::testing::Values(Discretisation::kSemiImplicit, Discretisation::kRk4,
                                         Discretisation::kForwardEuler),
                       ::testing::Values(0.001, 0.01)),
    [](const auto& param_info) {
      std::string label(decotune::to_string(std::get<0>(param_info.param)));
      for (char& c : label) {
        if (c == '-') c = '_';
      }
      return label + (std::get<1>(param_info.param) < 0.005 ? "_1ms" : "_10ms");
    });

TEST(Verification, TheMainJobsTunedSetAgreesEverywhere) {
  const Verification v = verify_channel(kTuned, Channel::kX, Discretisation::kSemiImplicit, 0.01,
                                        DesignTolerances{}, gps_large_error());
  for (const VerifiedQuantity& q : v.quantities) {
    ASSERT_TRUE(q.predicted && q.measured) << q.id;
    EXPECT_TRUE(q.agrees.value_or(false))
        << q.id << ": predicted " << *q.predicted << ", measured " << *q.measured;
  }
  for (const Rule& r : v.rules) EXPECT_NE(r.source, "measured") << r.id;
}

// The paper's corrector.filtering: the old model's 0.103 m FAIL was false; the prediction at
// the operating point is within a factor of 10 of the pass-through measured on seeds 1-8.
TEST(Verification, PaperCorrectorFilteringAgreesWithTheMeasuredPassThrough) {
  const Verification v = verify_channel(kPaper, Channel::kX, Discretisation::kSemiImplicit, 0.01,
                                        DesignTolerances{}, gps_large_error());
  const Rule& r = rule(v, "corrector.filtering");
  EXPECT_TRUE(r.passed);
  const double measured = *quantity(v, "corrector.position_noise_rms").measured;
  EXPECT_NEAR(measured, 5.7e-6, 0.1e-6);  // seeds 1-8, 1.2e-7 to 1.1e-5 m each
  EXPECT_LT(std::max(r.value / measured, measured / r.value), 10.0) << r.value;
}

// An underdamped corrector (alpha_c = 0.9, zeta = 0.18 balanced) is quasi-linear on the scenario:
// its natural frequency and damping are measured at the -90 degree crossing of y1 -> xh1 and
// agree with the balanced model (measured 1.143 rad/s and 0.183 against 1.142 and 0.182), as do
// its gains and its noise.
TEST(Verification, AnUnderdampedCorrectorsModeIsMeasured) {
  const ChannelEstimators e{{1.0, 0.3, 0.9, 0.9}, kPaper.observer};
  const Verification v = verify_channel(e, Channel::kX, Discretisation::kSemiImplicit, 0.001,
                                        DesignTolerances{}, gps_large_error());
  for (const char* id : {"corrector.omega_n", "corrector.zeta"}) {
    const VerifiedQuantity& q = quantity(v, id);
    ASSERT_TRUE(q.predicted && q.measured) << id << ": " << q.measurement;
    EXPECT_NEAR(*q.measured / *q.predicted, 1.0, 0.02) << id;
  }
  for (const VerifiedQuantity& q : v.quantities) {
    EXPECT_TRUE(q.agrees.value_or(false)) << q.id << ": " << q.model;
  }
}

// A measured value replaces a prediction and the verdict follows it.
TEST(Verification, UseMeasuredRetakesTheVerdict) {
  Rule r{"corrector.filtering", Channel::kX, true, 1e-4, "<=", 0.1, "model", Severity::kWarning,
         "", "predicted"};
  use_measured(r, 0.2, "3 seeds");
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.source, "measured");
  EXPECT_EQ(r.value, 0.2);
  EXPECT_EQ(r.equation, "model; measured: 3 seeds");
}

// What analyze --verify measures is the nominal scenario that the predictions describe: a
// scenario whose uncertain numbers have the fixed scenario's values as nominal measures the
// same noise as the fixed one, not each seed's draw of them, and says so.
TEST(Verification, MeasuresOnTheNominalScenario) {
  const DoubleIntegratorScenario fixed = nominal(gps_large_error());
  DoubleIntegratorScenario uncertain = fixed;
  uncertain.uncertain = {{"velocity_sensor.bias",
                          {.kind = Distribution::Kind::kUniform,
                           .a = -0.005,
                           .b = 0.005,
                           .nominal_value = fixed.velocity_sensor.bias}},
                         {"position_sensor.noise.std",
                          {.kind = Distribution::Kind::kUniform,
                           .a = 1.0,
                           .b = 2.0,
                           .nominal_value = fixed.position_sensor.noise.std}}};
  const auto run = [](const DoubleIntegratorScenario& s) {
    return verify_channel(kPaper, Channel::kX, Discretisation::kSemiImplicit, 0.01,
                          DesignTolerances{}, s);
  };
  const Verification a = run(fixed), b = run(uncertain);
  ASSERT_EQ(a.quantities.size(), b.quantities.size());
  for (std::size_t i = 0; i < a.quantities.size(); ++i) {
    EXPECT_EQ(a.quantities[i].measured, b.quantities[i].measured) << a.quantities[i].id;
  }
  const VerifiedQuantity& noise = quantity(b, "corrector.position_noise_rms");
  EXPECT_NE(noise.measurement.find("every uncertain number at its nominal value"),
            std::string::npos)
      << noise.measurement;
  EXPECT_EQ(quantity(a, "corrector.position_noise_rms").measurement.find("nominal"),
            std::string::npos);
}

TEST(Verification, IsDeterministic) {
  const auto run = [] {
    return verify_channel(kPaper, Channel::kX, Discretisation::kSemiImplicit, 0.01,
                          DesignTolerances{}, gps_large_error());
  };
  const Verification a = run(), b = run();
  ASSERT_EQ(a.quantities.size(), b.quantities.size());
  for (std::size_t i = 0; i < a.quantities.size(); ++i) {
    EXPECT_EQ(a.quantities[i].measured, b.quantities[i].measured) << a.quantities[i].id;
  }
}

}  // namespace
}  // namespace decotune::analysis
