// The tuning problem and its evaluation: spec validation, get/set, the open-loop replay against
// simulate() (bit for bit), the decoupling of corrector and observer, the aggregations, the
// thread-count invariance, the constraints, and tune() itself on short runs of gps-large-error
// and paper-flight.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <string>
#include <variant>
#include <vector>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/engine/flight.hpp"
#include "decotune/engine/simulator.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/tuning/problem.hpp"
#include "decotune/tuning/tune.hpp"

namespace decotune::tuning {
namespace {

// gps-large-error shortened to 20 s (metrics over 10-20 s).
DoubleIntegratorScenario short_gps(double duration_s = 20.0) {
  auto s = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  s.duration_s = duration_s;
  return s;
}

Candidate paper() {
  const presets::Preset p = presets::load_preset("paper");
  return {p.estimators, p.control};
}

// A set unlike the paper's in every estimator parameter, so a replay that ignored one of them
// would show.
Candidate non_default(Discretisation d = Discretisation::kSemiImplicit) {
  Candidate c = paper();
  for (Channel ch : kAllChannels) {
    c.estimators[ch].corrector = {0.5, 20.0, 0.2, 0.8};
    c.estimators[ch].observer = {10.0, 8.0, 0.5, 0.9};
  }
  c.estimators.discretisation = d;
  return c;
}

TuningSpec small_spec(int training = 2, int validation = 1) {
  TuningSpec spec;
  spec.training_seeds = training;
  spec.validation_seeds = validation;
  return spec;
}

std::string why_invalid(const TuningSpec& spec) {
  std::string why;
  EXPECT_FALSE(spec.is_valid(&why));
  return why;
}

// ---------------------------------------------------------------------------------------------
// The problem

TEST(TuningProblem, NamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(Quantity::kKa2); ++i) {
    const auto q = static_cast<Quantity>(i);
    EXPECT_EQ(parse_quantity(to_string(q)), q) << to_string(q);
    EXPECT_EQ(int(is_corrector(q)) + int(is_observer(q)) + int(is_control(q)), 1);
  }
  EXPECT_EQ(to_string(Quantity::kEpsO), "eps_o");
  EXPECT_EQ(parse_quantity("kp2"), Quantity::kKp2);
  EXPECT_FALSE(parse_quantity("K1"));
  for (auto a :
       {Aggregation::kMean, Aggregation::kWorst, Aggregation::kMeanPlusKStd, Aggregation::kCvar}) {
    EXPECT_EQ(parse_aggregation(to_string(a)), a);
  }
  EXPECT_EQ(to_string(Aggregation::kMeanPlusKStd), "mean-plus-k-std");
  EXPECT_FALSE(parse_aggregation("median"));
  EXPECT_TRUE(is_corrector(Quantity::kEpsC));
  EXPECT_TRUE(is_observer(Quantity::kAlphaO));
  EXPECT_TRUE(is_control(Quantity::kKa1));
  EXPECT_EQ(to_string(Part::kObserver), "observer");
}

TEST(TuningProblem, DefaultParametersAreTiedWithTheDocumentedBounds) {
  const auto p = default_parameters();
  ASSERT_EQ(p.size(), 8u);
  for (const FreeParameter& f : p) {
    EXPECT_FALSE(f.channel) << to_string(f.quantity);
    const std::string_view q = to_string(f.quantity);
    if (q[0] == 'k') {
      EXPECT_TRUE(f.log_scale);
      EXPECT_EQ(f.lower, 1e-2);
      EXPECT_EQ(f.upper, 1e3);
    } else if (q.starts_with("alpha")) {
      EXPECT_FALSE(f.log_scale);
      EXPECT_EQ(f.lower, 0.05);
      EXPECT_EQ(f.upper, 0.95);
    } else {
      EXPECT_FALSE(f.log_scale);
      EXPECT_EQ(f.lower, 0.05);
      EXPECT_EQ(f.upper, 0.99);
    }
  }
  EXPECT_TRUE(TuningSpec{}.is_valid());
}

TEST(TuningProblem, SpecValidationNamesTheField) {
  TuningSpec s;
  s.parameters[2].upper = s.parameters[2].lower;
  EXPECT_EQ(why_invalid(s), "parameters[2].upper must be > lower");

  s = {};
  s.parameters[0].lower = 0.0;  // k1, log scale
  EXPECT_EQ(why_invalid(s), "parameters[0].lower must be > 0 on a log scale");

  s = {};
  s.parameters[4].upper = 1.5;  // alpha_c
  EXPECT_EQ(why_invalid(s), "parameters[4].upper must be <= 1 (alpha_c)");

  s = {};
  s.parameters[6].lower = 0.0;  // eps_c, linear
  EXPECT_EQ(why_invalid(s), "parameters[6].lower must be > 0 (eps_c)");

  s = {};
  s.parameters[1].upper = std::nan("");
  EXPECT_EQ(why_invalid(s), "parameters[1].upper must be a finite number");

  s = {};
  s.parameters.push_back({Quantity::kK2, Channel::kY, 1.0, 2.0, false});  // k2 is tied already
  EXPECT_NE(why_invalid(s).find("parameters[8] sets k2 on channel y, which parameters[1]"),
            std::string::npos);

  s = {};
  s.parameters = {{Quantity::kKp1, std::nullopt, 1.0, 3.0, false},
                  {Quantity::kKp1, Channel::kZ, 1.0, 3.0, false}};
  EXPECT_NE(why_invalid(s).find("parameters[1] sets kp1"), std::string::npos);

  s = {};
  s.parameters.clear();
  EXPECT_NE(why_invalid(s).find("parameters"), std::string::npos);

  s = {};
  s.objective.cvar_alpha = 0.0;
  EXPECT_EQ(why_invalid(s), "objective.cvar_alpha must lie in (0, 1]");
  s.objective.cvar_alpha = 1.0;
  EXPECT_TRUE(s.is_valid());

  s = {};
  s.objective.k = -1.0;
  EXPECT_EQ(why_invalid(s), "objective.k must be a finite number >= 0");

  s = {};
  s.objective.weights.velocity_rms = -0.5;
  EXPECT_EQ(why_invalid(s), "objective.weights.velocity_rms must be a finite number >= 0");

  s = {};
  s.objective.weights = {0, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_NE(why_invalid(s).find("objective.weights"), std::string::npos);

  s = {};
  s.training_seeds = 0;
  EXPECT_EQ(why_invalid(s), "training_seeds must be >= 1");
  s = {};
  s.validation_seeds = -1;
  EXPECT_EQ(why_invalid(s), "validation_seeds must be >= 0");
  s = {};
  s.max_evaluations = 0;
  EXPECT_EQ(why_invalid(s), "max_evaluations must be >= 1");
  s = {};
  s.starts = 0;
  EXPECT_EQ(why_invalid(s), "starts must be >= 1");
  s = {};
  s.xtol_rel = -1.0;
  EXPECT_EQ(why_invalid(s), "xtol_rel must be a finite number >= 0");
  s = {};
  s.local_algorithm = Algorithm::kDirectL;
  EXPECT_NE(why_invalid(s).find("local_algorithm"), std::string::npos);
  s = {};
  s.constraints.max_chatter = -1.0;
  EXPECT_EQ(why_invalid(s), "constraints.max_chatter must be a finite number >= 0");
  s = {};
  s.constraints.ignore = {""};
  EXPECT_EQ(why_invalid(s), "constraints.ignore[0] must not be empty");
}

TEST(TuningProblem, GetSetRoundTripAndTiedSetsEveryChannel) {
  Candidate c = paper();
  const FreeParameter eps_c_on_z{Quantity::kEpsC, Channel::kZ, 0.1, 0.9, false};
  set(c.estimators, c.control, eps_c_on_z, 0.5);
  EXPECT_EQ(c.estimators[Channel::kZ].corrector.eps_c, 0.5);
  EXPECT_EQ(c.estimators[Channel::kX].corrector.eps_c, 1.0 / 1.2);
  EXPECT_EQ(get(c.estimators, c.control, eps_c_on_z), 0.5);

  const FreeParameter k4_tied{Quantity::kK4, std::nullopt, 1.0, 10.0, true};
  set(c.estimators, c.control, k4_tied, 9.0);
  for (Channel ch : kAllChannels) EXPECT_EQ(c.estimators[ch].observer.k4, 9.0);
  c.estimators[Channel::kX].observer.k4 = 7.0;  // a tied get reads channel x
  EXPECT_EQ(get(c.estimators, c.control, k4_tied), 7.0);

  const FreeParameter eps_o{Quantity::kEpsO, Channel::kPhi, 0.1, 0.9, false};
  set(c.estimators, c.control, eps_o, 0.25);
  EXPECT_EQ(c.estimators[Channel::kPhi].observer.eps_o, 0.25);

  const FreeParameter ka2{Quantity::kKa2, Channel::kY, 1.0, 9.0, false};  // channel ignored
  set(c.estimators, c.control, ka2, 6.5);
  EXPECT_EQ(c.control.ka2, 6.5);
  EXPECT_EQ(get(c.estimators, c.control, ka2), 6.5);

  for (int i = 0; i <= static_cast<int>(Quantity::kKa2); ++i) {
    const FreeParameter p{static_cast<Quantity>(i), Channel::kTheta, 0.0, 1.0, false};
    Candidate d = paper();
    set(d.estimators, d.control, p, 0.375);
    EXPECT_EQ(get(d.estimators, d.control, p), 0.375) << to_string(p.quantity);
  }
}

// ---------------------------------------------------------------------------------------------
// The evaluator

void expect_replay_equals_simulate(const DoubleIntegratorScenario& scenario, const Candidate& c) {
  const TuningSpec spec = small_spec(2, 1);
  const Evaluator ev(scenario, paper(), DesignTolerances{}, spec, 2);
  ASSERT_TRUE(ev.open_loop());
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kAll);
  ASSERT_EQ(r.runs.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    SimulationOptions options;
    options.seed = ev.seeds(SeedRole::kTraining)[i];
    const SimulationResult sim = simulate(scenario, c.estimators, options);
    ASSERT_EQ(sim.status, SimulationStatus::kCompleted);
    const Metrics& m = sim.metrics;
    const RunMetrics& run = r.runs[i];
    EXPECT_FALSE(run.diverged);
    EXPECT_EQ(run.position_rms, m.position_error.rms());
    EXPECT_EQ(run.position_max, m.position_error.max_abs());
    EXPECT_EQ(run.velocity_rms, m.velocity_error.rms());
    EXPECT_EQ(run.uncertainty_rms, m.uncertainty_error.rms());
    EXPECT_EQ(run.settling_time, m.position_settling_time_s.value_or(scenario.duration_s));
    const ObjectiveWeights w = spec.objective.weights;
    EXPECT_EQ(r.seed_costs[i], w.position_rms * m.position_error.rms() +
                                   w.uncertainty_rms * m.uncertainty_error.rms());
  }
}

TEST(TuningEvaluator, ReplayEqualsSimulateExactly) {
  expect_replay_equals_simulate(short_gps(), non_default());
}

TEST(TuningEvaluator, ReplayEqualsSimulateForOtherSchemesAndTheMeasuredStart) {
  DoubleIntegratorScenario s = short_gps();
  s.estimator_start = EstimatorStart::kMeasurement;
  s.position_tolerance_m = 5.0;  // so that the settling time is a number
  expect_replay_equals_simulate(s, non_default(Discretisation::kRk4));
  expect_replay_equals_simulate(short_gps(), non_default(Discretisation::kForwardEuler));
}

TEST(TuningEvaluator, CorrectorAndObserverCostsAreDecoupled) {
  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, small_spec(2, 0), 1);
  const Candidate a = non_default();
  Candidate other_observer = a, other_corrector = a;
  other_observer.estimators[Channel::kX].observer = {50.0, 15.0, 0.3, 0.5};
  other_corrector.estimators[Channel::kX].corrector = {2.0, 40.0, 0.3, 0.6};

  const CostReport c1 = ev.evaluate(a, SeedRole::kTraining, Part::kCorrector);
  const CostReport c2 = ev.evaluate(other_observer, SeedRole::kTraining, Part::kCorrector);
  EXPECT_EQ(c1.cost, c2.cost);
  EXPECT_EQ(c1.seed_costs, c2.seed_costs);
  EXPECT_EQ(c1.constraints, c2.constraints);
  EXPECT_NE(c1.cost, ev.evaluate(other_corrector, SeedRole::kTraining, Part::kCorrector).cost);

  const CostReport o1 = ev.evaluate(a, SeedRole::kTraining, Part::kObserver);
  const CostReport o2 = ev.evaluate(other_corrector, SeedRole::kTraining, Part::kObserver);
  EXPECT_EQ(o1.cost, o2.cost);
  EXPECT_EQ(o1.constraints, o2.constraints);
  EXPECT_NE(o1.cost, ev.evaluate(other_observer, SeedRole::kTraining, Part::kObserver).cost);

  // The parts skip the other estimator's metrics, and the whole is their sum per run.
  EXPECT_EQ(c1.runs[0].uncertainty_rms, 0.0);
  EXPECT_EQ(o1.runs[0].position_rms, 0.0);
  const CostReport all = ev.evaluate(a, SeedRole::kTraining, Part::kAll);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(all.seed_costs[i], c1.seed_costs[i] + o1.seed_costs[i]);
    EXPECT_EQ(all.runs[i].position_rms, c1.runs[i].position_rms);
    EXPECT_EQ(all.runs[i].uncertainty_rms, o1.runs[i].uncertainty_rms);
  }
}

TEST(TuningAggregation, HandComputedNumbers) {
  const std::vector<double> costs{3.0, 1.0, 10.0, 4.0, 2.0};
  Objective o;
  o.aggregation = Aggregation::kMean;
  EXPECT_DOUBLE_EQ(aggregate(costs, o), 4.0);
  o.aggregation = Aggregation::kWorst;
  EXPECT_EQ(aggregate(costs, o), 10.0);
  // Deviations -1, -3, 6, 0, -2: population variance (1 + 9 + 36 + 0 + 4) / 5 = 10.
  o.aggregation = Aggregation::kMeanPlusKStd;
  o.k = 2.0;
  EXPECT_DOUBLE_EQ(aggregate(costs, o), 4.0 + 2.0 * std::sqrt(10.0));
  o.k = 0.0;
  EXPECT_DOUBLE_EQ(aggregate(costs, o), 4.0);
  // CVaR at 0.25 of 5 runs: ceil(1.25) = 2 worst, (10 + 4) / 2.
  o.aggregation = Aggregation::kCvar;
  o.cvar_alpha = 0.25;
  EXPECT_DOUBLE_EQ(aggregate(costs, o), 7.0);
  o.cvar_alpha = 0.1;  // ceil(0.5) = 1: the worst
  EXPECT_EQ(aggregate(costs, o), 10.0);
  o.cvar_alpha = 1.0;  // all: the mean
  EXPECT_DOUBLE_EQ(aggregate(costs, o), 4.0);
  // 0.3 of 10 runs is 3 runs (0.3 * 10 is 3.0000000000000004 in doubles).
  const std::vector<double> ten{1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  o.cvar_alpha = 0.3;
  EXPECT_DOUBLE_EQ(aggregate(ten, o), 9.0);
  EXPECT_TRUE(std::isnan(aggregate(std::vector<double>{}, o)));
}

TEST(TuningAggregation, EvaluatorAggregatesItsSeedCosts) {
  TuningSpec spec = small_spec(4, 0);
  for (Aggregation a :
       {Aggregation::kMean, Aggregation::kWorst, Aggregation::kMeanPlusKStd, Aggregation::kCvar}) {
    spec.objective.aggregation = a;
    spec.objective.k = 1.5;
    spec.objective.cvar_alpha = 0.5;
    const Evaluator ev(short_gps(15.0), paper(), DesignTolerances{}, spec, 2);
    const CostReport r = ev.evaluate(paper(), SeedRole::kTraining, Part::kAll);
    ASSERT_EQ(r.seed_costs.size(), 4u);
    EXPECT_EQ(r.cost, aggregate(r.seed_costs, spec.objective)) << to_string(a);
  }
}

TEST(TuningEvaluator, ResultsDoNotDependOnTheThreadCount) {
  const TuningSpec spec = small_spec(5, 2);
  const Candidate c = non_default();
  std::vector<CostReport> reports;
  for (int threads : {1, 2, 3}) {
    const Evaluator ev(short_gps(), paper(), DesignTolerances{}, spec, threads);
    reports.push_back(ev.evaluate(c, SeedRole::kTraining, Part::kAll));
    reports.push_back(ev.evaluate(c, SeedRole::kValidation, Part::kCorrector));
  }
  for (std::size_t i = 2; i < reports.size(); ++i) {
    const CostReport& ref = reports[i % 2];
    EXPECT_EQ(reports[i].cost, ref.cost);
    EXPECT_EQ(reports[i].seed_costs, ref.seed_costs);
    EXPECT_EQ(reports[i].constraints, ref.constraints);
  }
}

// Threads the system will not start (here: no address space left for their stacks) are done
// without: the pool runs with those it could start and the costs are those of one thread, where
// std::thread's exception used to end the program (std::terminate from the pool's vector of
// joinable threads). Run in a child, whose address space is limited to what it uses plus room
// for the evaluation and about 16 thread stacks, not for 255. (AddressSanitizer reserves terabytes
// of address space, so the limit cannot be set under it.)
TEST(TuningEvaluator, ThreadsTheSystemRefusesAreDoneWithout) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "an address-space limit cannot be set under AddressSanitizer";
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  GTEST_SKIP() << "an address-space limit cannot be set under AddressSanitizer";
#endif
#endif
  const TuningSpec spec = small_spec(3, 1);
  const Candidate c = non_default();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const Evaluator one(short_gps(), paper(), DesignTolerances{}, spec, 1);
    const CostReport ref = one.evaluate(c, SeedRole::kTraining, Part::kAll);
    std::ifstream statm("/proc/self/statm");
    std::size_t pages = 0;
    statm >> pages;
    const rlim_t used = static_cast<rlim_t>(pages) * static_cast<rlim_t>(sysconf(_SC_PAGESIZE));
    // Room for the evaluation and about 16 thread stacks (glibc gives a thread RLIMIT_STACK,
    // 8 MiB by default), not for 255.
    rlimit stack{};
    getrlimit(RLIMIT_STACK, &stack);
    const rlim_t stack_bytes = stack.rlim_cur == RLIM_INFINITY || stack.rlim_cur < (1U << 20U)
                                   ? (8U << 20U)
                                   : stack.rlim_cur;
    const rlim_t margin = (64U << 20U) + 16 * stack_bytes;
    const rlimit limit{used + margin, used + margin};
    if (pages == 0 || setrlimit(RLIMIT_AS, &limit) != 0) _exit(4);
    int code = 5;
    try {
      const Evaluator many(short_gps(), paper(), DesignTolerances{}, spec, kMaxThreads);
      const CostReport r = many.evaluate(c, SeedRole::kTraining, Part::kAll);
      if (many.threads() >= kMaxThreads) {
        code = 7;  // every thread started: the limit refused none, the test proves nothing
      } else {
        code = r.cost == ref.cost && r.seed_costs == ref.seed_costs ? 0 : 3;
      }
    } catch (...) {
      code = 6;
    }
    _exit(code);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0)
      << "3: other costs, 4: no limit set, 6: an exception, 7: no thread was refused";
}

TEST(TuningEvaluator, FlightResultsDoNotDependOnTheThreadCount) {
  auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  flight.duration_s = 12.0;
  flight.settle_after_s = 6.0;
  const TuningSpec spec = small_spec(3, 0);
  std::vector<double> costs;
  for (int threads : {1, 2, 3}) {
    const Evaluator ev(flight, paper(), DesignTolerances{}, spec, threads);
    EXPECT_FALSE(ev.open_loop());
    const CostReport r = ev.evaluate(paper(), SeedRole::kTraining, Part::kAll);
    ASSERT_EQ(r.runs.size(), 3u);
    EXPECT_FALSE(r.runs[0].diverged);
    EXPECT_GT(r.runs[0].tracking_rms, 0.0);
    EXPECT_GT(r.runs[0].control_effort, 0.0);
    costs.push_back(r.cost);
  }
  EXPECT_EQ(costs[0], costs[1]);
  EXPECT_EQ(costs[0], costs[2]);
}

TEST(TuningEvaluator, FlightMetricsComeFromTheFlight) {
  auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  flight.duration_s = 12.0;
  flight.settle_after_s = 6.0;
  TuningSpec spec = small_spec(1, 0);
  // A flight is scored with the flight weights; the open loop's are not read.
  spec.objective.flight_weights = {1.0, 0.5, 0.25, 0.0, 0.0, 0.1, 2.0, 3.0};
  spec.objective.weights = {7.0, 7.0, 7.0, 7.0, 0.0, 7.0, 7.0, 7.0};
  const Evaluator ev(flight, paper(), DesignTolerances{}, spec, 1);
  const Candidate c = paper();
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kAll);
  FlightOptions options;
  options.seed = ev.seeds(SeedRole::kTraining)[0];
  const FlightResult f = simulate_flight(flight, c.estimators, c.control, options);
  const FlightMetrics& m = f.metrics;
  const RunMetrics& run = r.runs[0];
  EXPECT_EQ(run.position_rms, m.position_error.rms());
  EXPECT_EQ(run.position_max, m.position_error.max_abs());
  EXPECT_EQ(run.velocity_rms, std::sqrt(m.rate_error[0].rms() * m.rate_error[0].rms() +
                                        m.rate_error[1].rms() * m.rate_error[1].rms() +
                                        m.rate_error[2].rms() * m.rate_error[2].rms()));
  EXPECT_EQ(run.uncertainty_rms, m.uncertainty_norm_error.rms());
  EXPECT_EQ(run.tracking_rms, m.tracking_error.rms());
  EXPECT_EQ(run.control_effort, m.torque.rms());
  EXPECT_DOUBLE_EQ(r.cost, 1.0 * run.position_rms + 0.5 * run.position_max +
                               0.25 * run.velocity_rms + 0.1 * run.uncertainty_rms +
                               2.0 * run.tracking_rms + 3.0 * run.control_effort);
  EXPECT_THROW((void)ev.evaluate(c, SeedRole::kTraining, Part::kCorrector), std::invalid_argument);
}

TEST(TuningEvaluator, DivergedRunsCostThePenalty) {
  // RK4 at Ts = 10 ms with k2 / eps_c^3 = 8e6 (1/s at unit error): far outside its stability
  // region, the estimate leaves every bound.
  Candidate c = paper();
  c.estimators.discretisation = Discretisation::kRk4;
  c.estimators[Channel::kX].corrector = {1e3, 1e3, 0.9, 0.05};
  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, small_spec(2, 0), 1);
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kCorrector);
  EXPECT_TRUE(r.runs[0].diverged);
  EXPECT_EQ(r.seed_costs[0], 1e6);
  EXPECT_EQ(r.cost, 1e6);
  SimulationOptions options;
  options.seed = ev.seeds(SeedRole::kTraining)[0];
  EXPECT_EQ(simulate(short_gps(), c.estimators, options).status, SimulationStatus::kDiverged);
}

// A flight whose vehicle tumbles is cut short at the loss: its metrics up to then can look
// better than a whole flight's, so a lost run must cost the penalty like a diverged one. With
// ka1 = 13.8, ka2 = 0.108 (a gain set an unpenalised search once picked) the paper's vehicle
// tumbles within its 120 s flight.
TEST(TuningEvaluator, LostFlightsCostThePenalty) {
  auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  flight.settle_after_s = 10.0;
  Candidate c = paper();
  c.control.ka1 = 13.8;
  c.control.ka2 = 0.108;
  const Evaluator ev(flight, paper(), DesignTolerances{}, small_spec(1, 0), 1);
  FlightOptions options;
  options.seed = ev.seeds(SeedRole::kTraining)[0];
  ASSERT_EQ(simulate_flight(flight, c.estimators, c.control, options).status,
            SimulationStatus::kLost);
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kAll);
  EXPECT_TRUE(r.runs[0].diverged);
  EXPECT_EQ(r.cost, 1e6);
}

TEST(TuningEvaluator, ChatterIsAPropertyOfTheParametersAddedToEveryRun) {
  TuningSpec spec = small_spec(2, 0);
  spec.objective.weights.chatter = 2.0;
  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, spec, 1);
  const Candidate c = non_default(Discretisation::kForwardEuler);
  const double band = analysis::corrector_chatter(c.estimators[Channel::kX].corrector,
                                                  Discretisation::kForwardEuler, 0.01)
                          .simulated;
  EXPECT_GT(band, 0.0);
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kCorrector);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(r.seed_costs[i], r.runs[i].position_rms + 2.0 * band);
  }
  // The observer's part has no chatter term.
  const CostReport o = ev.evaluate(c, SeedRole::kTraining, Part::kObserver);
  EXPECT_DOUBLE_EQ(o.seed_costs[0], 0.1 * o.runs[0].uncertainty_rms);
}

// Open loop tunes the scenario's own channel (a parameter of another channel is refused), so
// its scenario rules always apply: a scenario on theta (in rad) keeps them as theta's
// constraints, exactly the rules check_channel gives theta on it.
TEST(TuningEvaluator, AnAttitudeScenarioKeepsItsScenarioRulesAsConstraints) {
  DoubleIntegratorScenario s = short_gps();
  s.channel = Channel::kTheta;
  const Evaluator ev(s, paper(), DesignTolerances{}, small_spec(1, 0), 1);
  const std::vector<std::string> ids = ev.constraint_ids(Part::kAll);
  const auto rules = analysis::check_channel(paper().estimators[Channel::kTheta], Channel::kTheta,
                                             Discretisation::kSemiImplicit, 0.01,
                                             DesignTolerances{}, analysis::rule_context(s));
  ASSERT_EQ(ids.size(), rules.size());
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], "theta:" + rules[i].id);
  for (std::string_view id : analysis::kScenarioRuleIds) {
    EXPECT_NE(std::find(ids.begin(), ids.end(), "theta:" + std::string(id)), ids.end()) << id;
  }
}

TEST(TuningEvaluator, ConstraintsAreTheRulesOfTheTouchedChannelsScaled) {
  TuningSpec spec = small_spec(1, 0);
  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, spec, 1);
  const std::vector<std::string> ids = ev.constraint_ids(Part::kAll);
  // The scenario's channel only (tied parameters in open loop), every rule of check_channel.
  const auto rules = analysis::check_channel(
      paper().estimators[Channel::kX], Channel::kX, Discretisation::kSemiImplicit, 0.01,
      DesignTolerances{}, analysis::rule_context(short_gps()));
  ASSERT_EQ(ids.size(), rules.size());
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], "x:" + rules[i].id);

  const CostReport r = ev.evaluate(paper(), SeedRole::kTraining, Part::kAll);
  ASSERT_EQ(r.constraints.size(), ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const analysis::Rule& rule = rules[i];
    if (rule.value != rule.threshold) {
      EXPECT_EQ(r.constraints[i] <= 0.0, rule.passed) << ids[i];
    }
    if (ids[i] == "x:observer.no_oscillation") {
      // k4 = 4 against 2 sqrt(20): g = (2 sqrt(20) - 4) / (2 sqrt(20)).
      EXPECT_DOUBLE_EQ(r.constraints[i], (2.0 * std::sqrt(20.0) - 4.0) / (2.0 * std::sqrt(20.0)));
    }
    if (ids[i] == "x:corrector.range.k1") {
      EXPECT_DOUBLE_EQ(r.constraints[i], -1.0);  // k1 = 1 > 0: a zero threshold scales by 1
    }
  }

  // Parts keep their own rules, in the same order.
  for (Part part : {Part::kCorrector, Part::kObserver}) {
    const auto part_ids = ev.constraint_ids(part);
    const CostReport pr = ev.evaluate(paper(), SeedRole::kTraining, part);
    ASSERT_EQ(pr.constraints.size(), part_ids.size());
    std::size_t j = 0;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const bool corrector = ids[i].starts_with("x:corrector.");
      if (corrector != (part == Part::kCorrector)) continue;
      ASSERT_LT(j, part_ids.size());
      EXPECT_EQ(part_ids[j], ids[i]);
      EXPECT_EQ(pr.constraints[j], r.constraints[i]);
      ++j;
    }
    EXPECT_EQ(j, part_ids.size());
  }
}

TEST(TuningEvaluator, WarningsIgnoreAndUserConstraints) {
  TuningSpec spec = small_spec(1, 0);
  spec.parameters = {{Quantity::kK3, Channel::kX, 1.0, 100.0, true}};
  spec.constraints.warnings = false;
  spec.constraints.min_observer_damping = 0.7;
  spec.constraints.max_corrector_bandwidth = 10.0;  // no corrector parameter is free: left out
  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, spec, 1);
  const auto ids = ev.constraint_ids(Part::kAll);
  ASSERT_FALSE(ids.empty());
  EXPECT_EQ(ids.back(), "x:min_observer_damping");
  for (const std::string& id : ids) {
    EXPECT_TRUE(id.starts_with("x:observer.") || id == "x:min_observer_damping") << id;
    EXPECT_NE(id, "x:observer.no_oscillation");  // a warning
    EXPECT_NE(id, "x:observer.chatter");
  }
  EXPECT_TRUE(ev.constraint_ids(Part::kCorrector).empty());

  // zeta_o = k4 Omega(0.8) / (2 sqrt(k3 Omega(0.6))) for the paper's observer, against 0.7.
  const Candidate c = paper();
  const CostReport r = ev.evaluate(c, SeedRole::kTraining, Part::kAll);
  const double zeta =
      analysis::observer_quasi_linear(c.estimators[Channel::kX].observer, 0.1).damping();
  EXPECT_DOUBLE_EQ(r.constraints.back(), (0.7 - zeta) / 0.7);

  spec.constraints.warnings = true;
  spec.constraints.ignore = {"observer.range", "x:observer.chatter"};
  const Evaluator ev2(short_gps(), paper(), DesignTolerances{}, spec, 1);
  const auto ids2 = ev2.constraint_ids(Part::kAll);
  EXPECT_EQ(ids2, (std::vector<std::string>{"x:observer.hurwitz", "x:observer.no_oscillation",
                                            "x:observer.filtering", "x:min_observer_damping"}));
}

TEST(TuningEvaluator, RefusesWhatItCannotEvaluate) {
  TuningSpec spec = small_spec(1, 0);
  spec.parameters.push_back({Quantity::kKp2, std::nullopt, 1.0, 10.0, false});
  try {
    const Evaluator ev(short_gps(), paper(), DesignTolerances{}, spec, 1);
    ADD_FAILURE() << "a control gain in open loop was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("parameters[8]"), std::string::npos) << e.what();
  }
  spec = small_spec(1, 0);
  spec.parameters[0].channel = Channel::kZ;  // gps-large-error runs channel x
  EXPECT_THROW(Evaluator(short_gps(), paper(), DesignTolerances{}, spec, 1), std::invalid_argument);
  spec = small_spec(1, 0);
  spec.parameters[0].upper = 0.0;
  EXPECT_THROW(Evaluator(short_gps(), paper(), DesignTolerances{}, spec, 1), std::invalid_argument);
  DoubleIntegratorScenario s = short_gps();
  s.settle_after_s = s.duration_s;
  EXPECT_THROW(Evaluator(s, paper(), DesignTolerances{}, small_spec(1, 0), 1),
               std::invalid_argument);

  const Evaluator ev(short_gps(), paper(), DesignTolerances{}, small_spec(1, 0), 1);
  Candidate c = paper();
  c.estimators.sample_period_s = 0.005;  // the runs were recorded at 10 ms
  EXPECT_THROW((void)ev.evaluate(c, SeedRole::kTraining, Part::kAll), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// tune()

TEST(TuningTune, LowersTheCostOfGpsLargeError) {
  TuningSpec spec = small_spec(3, 2);
  spec.max_evaluations = 60;
  const Candidate start = paper();
  int calls = 0;
  TuneOptions options;
  options.threads = 2;
  options.progress = [&](Part part, const Progress& p) {
    EXPECT_NE(part, Part::kAll);
    EXPECT_GE(p.evaluations, 1);
    ++calls;
    return true;
  };
  const TuneResult r = tune(short_gps(), start, DesignTolerances{}, spec, options);
  EXPECT_TRUE(r.decoupled);
  ASSERT_EQ(r.sub_problems.size(), 2u);
  EXPECT_EQ(r.sub_problems[0].part, Part::kCorrector);
  EXPECT_EQ(r.sub_problems[0].parameters.size(), 4u);
  EXPECT_EQ(r.sub_problems[1].part, Part::kObserver);
  EXPECT_LE(r.evaluations, 120);
  EXPECT_EQ(r.evaluations,
            r.sub_problems[0].summary.evaluations + r.sub_problems[1].summary.evaluations);
  EXPECT_EQ(calls, r.evaluations);
  EXPECT_NE(r.termination, Termination::kFailure);
  EXPECT_EQ(r.initial, start);  // inside the default bounds: nothing clamped

  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_EQ(r.initial_cost, r.initial_training.cost);
  EXPECT_EQ(r.final_cost, r.final_training.cost);
  EXPECT_TRUE(std::isfinite(r.final_validation_cost));
  EXPECT_EQ(r.final_validation.runs.size(), 2u);
  EXPECT_EQ(r.final_training.constraints.size(), r.constraint_ids.size());

  // The paper's set fails observer.no_oscillation (a warning, a constraint by default); the
  // search ends feasible: every rule of `decotune check` on channel x holds at the result.
  for (std::size_t i = 0; i < r.constraint_ids.size(); ++i) {
    if (r.constraint_ids[i] == "x:observer.no_oscillation") {
      EXPECT_GT(r.initial_training.constraints[i], 0.0);
    }
    EXPECT_LE(r.final_training.constraints[i], 0.0) << r.constraint_ids[i];
  }
  for (const FreeParameter& p : spec.parameters) {
    const double v = get(r.tuned.estimators, r.tuned.control, p);
    EXPECT_GE(v, p.lower);
    EXPECT_LE(v, p.upper);
    for (Channel ch : kAllChannels) {  // tied: every channel carries the value
      EXPECT_EQ(get(r.tuned.estimators, r.tuned.control,
                    FreeParameter{p.quantity, ch, p.lower, p.upper, p.log_scale}),
                v);
    }
  }
}

TEST(TuningTune, AProgressCallbackThatSaysStopStopsTheRun) {
  TuningSpec spec = small_spec(2, 1);
  spec.max_evaluations = 200;
  TuneOptions options;
  options.threads = 2;
  options.progress = [](Part, const Progress& p) { return p.evaluations < 5; };
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, options);
  EXPECT_EQ(r.termination, Termination::kStopped);
  EXPECT_LE(r.evaluations, 6);
  ASSERT_EQ(r.sub_problems.size(), 1u);  // the observer's search never started
  // The best of five points: the most feasible first (the paper's corrector fails
  // corrector.filtering, a warning), so not necessarily cheaper than the start.
  EXPECT_TRUE(std::isfinite(r.final_cost));
  EXPECT_EQ(r.final_training.runs.size(), 2u);
  for (const FreeParameter& p : spec.parameters) {
    const double v = get(r.tuned.estimators, r.tuned.control, p);
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, p.lower);
    EXPECT_LE(v, p.upper);
  }
}

// The window closing during a run: the result is dropped, so the stop skips the before/after
// evaluations of the whole set on every seed and returns what it has.
TEST(TuningTune, AnAbandonedRunReturnsWithoutTheBeforeAfterEvaluations) {
  TuningSpec spec = small_spec(2, 3);
  spec.max_evaluations = 200;
  std::atomic<bool> abandon{false};
  TuneOptions options;
  options.threads = 2;
  options.progress = [&](Part, const Progress& p) {
    if (p.evaluations >= 5) abandon.store(true);
    return true;  // only the abandon stops it
  };
  options.abandon = [&] { return abandon.load(); };
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, options);
  EXPECT_TRUE(r.abandoned);
  EXPECT_EQ(r.termination, Termination::kStopped);
  EXPECT_EQ(r.evaluations, 5);
  ASSERT_EQ(r.sub_problems.size(), 1u);  // the observer's search never started
  EXPECT_TRUE(r.initial_training.runs.empty());
  EXPECT_TRUE(r.final_training.runs.empty());
  EXPECT_TRUE(r.initial_validation.runs.empty());
  EXPECT_TRUE(r.final_validation.runs.empty());
  EXPECT_TRUE(std::isnan(r.final_cost));
  EXPECT_TRUE(std::isnan(r.final_validation_cost));
  // The best set so far is still there, in the bounds.
  for (const FreeParameter& p : spec.parameters) {
    const double v = get(r.tuned.estimators, r.tuned.control, p);
    EXPECT_GE(v, p.lower);
    EXPECT_LE(v, p.upper);
  }

  // Abandoned without a progress callback: ends at the first evaluation.
  TuneOptions only_abandon;
  only_abandon.threads = 2;
  only_abandon.abandon = [] { return true; };
  const TuneResult at_once = tune(short_gps(), paper(), DesignTolerances{}, spec, only_abandon);
  EXPECT_TRUE(at_once.abandoned);
  EXPECT_EQ(at_once.evaluations, 1);
  EXPECT_TRUE(at_once.final_validation.runs.empty());

  // A stop that does not abandon (Ctrl-C of decotune tune) still evaluates the best set.
  TuneOptions stop;
  stop.threads = 2;
  stop.progress = [](Part, const Progress& p) { return p.evaluations < 5; };
  stop.abandon = [] { return false; };
  const TuneResult stopped = tune(short_gps(), paper(), DesignTolerances{}, spec, stop);
  EXPECT_FALSE(stopped.abandoned);
  EXPECT_EQ(stopped.termination, Termination::kStopped);
  EXPECT_EQ(stopped.final_training.runs.size(), 2u);
  EXPECT_EQ(stopped.final_validation.runs.size(), 3u);
  EXPECT_TRUE(std::isfinite(stopped.final_cost));
  EXPECT_TRUE(stopped.tuned == r.tuned);  // the same five evaluations, the same best set
}

TEST(TuningTune, ProgressCarriesTheBestSetSoFar) {
  TuningSpec spec = small_spec(2, 1);
  spec.max_evaluations = 12;
  std::vector<std::pair<Part, Progress>> seen;
  TuneOptions options;
  options.threads = 2;
  options.progress = [&](Part part, const Progress& p) {
    seen.emplace_back(part, p);
    return true;
  };
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, options);
  ASSERT_EQ(r.sub_problems.size(), 2u);
  ASSERT_EQ(seen.size(), static_cast<std::size_t>(r.evaluations));
  for (const auto& [part, p] : seen) {
    ASSERT_EQ(p.parameters.size(), spec.parameters.size());
    EXPECT_EQ(p.best_x.size(), 4u);  // four free parameters per estimator
  }
  // The first call of each search: its start, the earlier search's result for the rest.
  const std::size_t corrector_evaluations = r.sub_problems[0].summary.evaluations;
  const Progress& observer_first = seen[corrector_evaluations].second;
  EXPECT_EQ(seen[corrector_evaluations].first, Part::kObserver);
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const FreeParameter& p = spec.parameters[i];
    const double start = get(r.initial.estimators, r.initial.control, p);
    EXPECT_DOUBLE_EQ(seen.front().second.parameters[i], start) << to_string(p.quantity);
    if (is_corrector(p.quantity)) {
      EXPECT_EQ(observer_first.parameters[i], get(r.tuned.estimators, r.tuned.control, p));
    }
  }
  // The last call: the tuned set, the cost history's last value.
  for (std::size_t i = 0; i < spec.parameters.size(); ++i) {
    const FreeParameter& p = spec.parameters[i];
    const double tuned = get(r.tuned.estimators, r.tuned.control, p);
    EXPECT_DOUBLE_EQ(seen.back().second.parameters[i], tuned) << to_string(p.quantity);
  }
  EXPECT_EQ(seen.back().second.best_cost, r.sub_problems[1].summary.history.back());
}

TEST(TuningTune, CoupledOpenLoopRunsOneProblemAndStartIsClamped) {
  TuningSpec spec = small_spec(2, 0);
  spec.decoupled = false;
  spec.max_evaluations = 15;
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 0.5, true},
                     {Quantity::kK3, std::nullopt, 1.0, 100.0, true}};
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 1});
  EXPECT_FALSE(r.decoupled);
  ASSERT_EQ(r.sub_problems.size(), 1u);
  EXPECT_EQ(r.sub_problems[0].part, Part::kAll);
  EXPECT_EQ(r.initial.estimators[Channel::kX].corrector.k1, 0.5);  // paper's 1, clamped
  EXPECT_LE(r.final_cost, r.initial_cost);
  EXPECT_TRUE(std::isnan(r.final_validation_cost));  // no validation seeds
  EXPECT_TRUE(r.scenarios.empty());                   // so nothing to compare on

  spec.objective.weights = {0, 0, 0, 0, 0, 1.0, 0, 0};  // k1 has no weight now
  spec.decoupled = true;
  const TuneResult only_observer =
      tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 1});
  ASSERT_EQ(only_observer.sub_problems.size(), 1u);
  EXPECT_EQ(only_observer.sub_problems[0].part, Part::kObserver);
  EXPECT_EQ(only_observer.tuned.estimators[Channel::kX].corrector.k1, 0.5);
}

TEST(TuningTune, FlightSmoke) {
  auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  flight.duration_s = 30.0;
  flight.settle_after_s = 15.0;
  TuningSpec spec = small_spec(1, 1);
  spec.max_evaluations = 12;
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.1, 10.0, true},
                     {Quantity::kKp1, std::nullopt, 1.0, 5.0, false}};
  spec.constraints.warnings = false;
  const TuneResult r = tune(flight, paper(), DesignTolerances{}, spec, {.threads = 2});
  EXPECT_FALSE(r.decoupled);
  ASSERT_EQ(r.sub_problems.size(), 1u);
  EXPECT_EQ(r.sub_problems[0].part, Part::kAll);
  EXPECT_LE(r.evaluations, 12);
  EXPECT_LE(r.final_cost, r.initial_cost);
  EXPECT_TRUE(std::isfinite(r.final_validation_cost));
  // Tied k1 touches all six channels' correctors: their error rules.
  EXPECT_EQ(r.constraint_ids.front(), "x:corrector.range.k1");
  EXPECT_EQ(r.constraint_ids.back().substr(0, 4), "phi:");
}

// ---------------------------------------------------------------------------------------------
// Bounds, sensitivity and spread

TEST(TuningBounds, FlagsWithinOnePercentOnTheParametersOwnScale) {
  // The paper's set lies inside the default bounds, none within 1 % of one.
  EXPECT_TRUE(bound_flags(default_parameters(), paper()).empty());

  Candidate c = paper();
  const std::vector<FreeParameter> params = {
      {Quantity::kK1, std::nullopt, 0.01, 1000.0, true},  // log: 1 % is a factor 1.122
      {Quantity::kK2, std::nullopt, 0.01, 1000.0, true},
      {Quantity::kAlphaC, std::nullopt, 0.05, 0.995, false},  // 1 is 0.005 away: hard
      {Quantity::kEpsC, std::nullopt, 0.05, 0.99, false},
      {Quantity::kAlphaO, std::nullopt, 0.0, 0.5, false},  // 0 is the validity limit: hard
      {Quantity::kEpsO, std::nullopt, 0.05, 0.95, false},
  };
  set(c.estimators, c.control, params[0], 0.0112);  // log distance 0.99 %: flagged, lower
  set(c.estimators, c.control, params[1], 0.0113);  // 1.06 %: not flagged
  set(c.estimators, c.control, params[2], 0.99);    // (0.995 - 0.99)/0.945 = 0.53 %: upper
  set(c.estimators, c.control, params[3], 0.99);    // on the bound; 1 is 1.06 % away: soft
  set(c.estimators, c.control, params[4], 0.004);   // 0.8 %: lower, at the limit 0
  set(c.estimators, c.control, params[5], 0.9);     // 5.6 %: not flagged
  const std::vector<BoundFlag> flags = bound_flags(params, c);
  ASSERT_EQ(flags.size(), 4u);
  EXPECT_EQ(flags[0].parameter, 0u);
  EXPECT_FALSE(flags[0].upper);
  EXPECT_EQ(flags[0].limit, 0.01);
  EXPECT_EQ(flags[0].value, 0.0112);
  EXPECT_FALSE(flags[0].hard);
  EXPECT_NE(flags[0].advice.find("widen the range: lower k1's lower bound"), std::string::npos)
      << flags[0].advice;
  EXPECT_EQ(flags[1].parameter, 2u);
  EXPECT_TRUE(flags[1].upper);
  EXPECT_TRUE(flags[1].hard);
  EXPECT_NE(flags[1].advice.find("alpha_c must be < 1"), std::string::npos) << flags[1].advice;
  EXPECT_EQ(flags[2].parameter, 3u);
  EXPECT_TRUE(flags[2].upper);
  EXPECT_FALSE(flags[2].hard);
  EXPECT_NE(flags[2].advice.find("raise eps_c's upper bound"), std::string::npos);
  EXPECT_NE(flags[2].advice.find("below 1"), std::string::npos) << flags[2].advice;
  EXPECT_EQ(flags[3].parameter, 4u);
  EXPECT_FALSE(flags[3].upper);
  EXPECT_TRUE(flags[3].hard);
  EXPECT_NE(flags[3].advice.find("alpha_o must be > 0"), std::string::npos) << flags[3].advice;
}

TEST(TuningBounds, ATuneWhoseOptimumLiesBelowTheRangeIsFlaggedAndOneInsideIsNot) {
  // On gps-large-error the corrector's position error falls with k1 well below 2 (the main job
  // ends at 0.01): in [2, 5] the search ends on the lower bound.
  TuningSpec spec = small_spec(2, 1);
  spec.max_evaluations = 30;
  spec.parameters = {{Quantity::kK1, std::nullopt, 2.0, 5.0, true}};
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 2});
  const std::vector<BoundFlag> flags = bound_flags(spec.parameters, r.tuned);
  ASSERT_EQ(flags.size(), 1u) << r.tuned.estimators[Channel::kX].corrector.k1;
  EXPECT_EQ(flags[0].parameter, 0u);
  EXPECT_FALSE(flags[0].upper);
  EXPECT_EQ(flags[0].limit, 2.0);
  EXPECT_FALSE(flags[0].hard);

  // One evaluation: the search ends at the start, the paper's k1 = 1, inside [0.01, 100].
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 100.0, true}};
  spec.max_evaluations = 1;
  const TuneResult inside = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 2});
  EXPECT_EQ(inside.tuned.estimators[Channel::kX].corrector.k1, 1.0);
  EXPECT_TRUE(bound_flags(spec.parameters, inside.tuned).empty());
}

TEST(TuningSpread, HandComputedNumbers) {
  const std::vector<double> v = {4.0, 1.0, 10.0, 2.0, 3.0};
  const Spread s = spread(v);
  EXPECT_DOUBLE_EQ(s.mean, 4.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(10.0));  // (0 + 9 + 36 + 4 + 1) / 5
  EXPECT_EQ(s.worst, 10.0);
  EXPECT_DOUBLE_EQ(s.p90, 7.6);  // rank 0.9 * 4 = 3.6: 4 + 0.6 (10 - 4)
  const Spread one = spread(std::vector<double>{2.5});
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.worst, 2.5);
  EXPECT_EQ(one.p90, 2.5);
  EXPECT_TRUE(std::isnan(spread(std::vector<double>{}).mean));
}

// A two-parameter tune of gps-large-error with the sensitivity.
TuneResult sensitivity_run(int threads) {
  TuningSpec spec = small_spec(2, 3);
  spec.max_evaluations = 15;
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 100.0, true},
                     {Quantity::kAlphaO, std::nullopt, 0.05, 0.95, false}};
  TuneOptions options;
  options.threads = threads;
  options.sensitivity = true;
  return tune(short_gps(), paper(), DesignTolerances{}, spec, options);
}

TEST(TuningSensitivity, FourRowsPerParameterOnTheValidationSeedsAndFactorOneIsTheTunedCost) {
  const TuneResult r = sensitivity_run(2);
  TuningSpec spec = small_spec(2, 3);
  spec.max_evaluations = 15;
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 100.0, true},
                     {Quantity::kAlphaO, std::nullopt, 0.05, 0.95, false}};
  ASSERT_EQ(r.sensitivity.size(), 8u);
  EXPECT_GE(r.sensitivity_elapsed_s, 0.0);
  for (std::size_t i = 0; i < r.sensitivity.size(); ++i) {
    const SensitivityRow& row = r.sensitivity[i];
    const FreeParameter& p = spec.parameters[i / 4];
    EXPECT_EQ(row.parameter, i / 4);
    EXPECT_EQ(row.factor, kSensitivityFactors[i % 4]);
    const double wanted = get(r.tuned.estimators, r.tuned.control, p) * row.factor;
    EXPECT_EQ(row.value, std::clamp(wanted, p.lower, p.upper));
    EXPECT_EQ(row.clipped, wanted < p.lower || wanted > p.upper);
    EXPECT_EQ(row.report.runs.size(), 3u);  // the validation seeds
    EXPECT_TRUE(std::isfinite(row.report.cost));
  }
  // The check row: factor 1 on the same seeds gives the tuned set's validation cost, exactly,
  // and a row re-evaluated by hand gives the row.
  const Evaluator evaluator(short_gps(), paper(), DesignTolerances{}, spec, 1);
  const std::vector<double> one = {1.0};
  const auto base = sensitivity(evaluator, r.tuned, spec.parameters, one);
  ASSERT_EQ(base.size(), 2u);
  for (const SensitivityRow& row : base) {
    EXPECT_EQ(row.report.cost, r.final_validation.cost);
    EXPECT_EQ(row.report.seed_costs, r.final_validation.seed_costs);
    EXPECT_FALSE(row.clipped);
  }
  Candidate c = r.tuned;
  set(c.estimators, c.control, spec.parameters[1], r.sensitivity[6].value);
  EXPECT_EQ(evaluator.evaluate(c, SeedRole::kValidation, Part::kAll).cost,
            r.sensitivity[6].report.cost);
  // Without the option there is none.
  EXPECT_TRUE(
      tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 1}).sensitivity.empty());
}

TEST(TuningSensitivity, RowsDoNotDependOnTheThreadCount) {
  const TuneResult one = sensitivity_run(1);
  const TuneResult two = sensitivity_run(2);
  ASSERT_EQ(one.sensitivity.size(), two.sensitivity.size());
  for (std::size_t i = 0; i < one.sensitivity.size(); ++i) {
    EXPECT_EQ(one.sensitivity[i].value, two.sensitivity[i].value);
    EXPECT_EQ(one.sensitivity[i].report.cost, two.sensitivity[i].report.cost);
    EXPECT_EQ(one.sensitivity[i].report.seed_costs, two.sensitivity[i].report.seed_costs);
  }
}

TEST(TuningSpread, EqualsADirectComputationOverThePerSeedMetrics) {
  const TuneResult r = sensitivity_run(2);
  for (const CostReport* report :
       {&r.initial_training, &r.final_training, &r.initial_validation, &r.final_validation}) {
    std::vector<double> v;
    for (const RunMetrics& m : report->runs) v.push_back(m.position_rms);
    ASSERT_GE(v.size(), 2u);
    double sum = 0.0, worst = v[0];
    for (double x : v) {
      sum += x;
      worst = std::max(worst, x);
    }
    const double mean = sum / static_cast<double>(v.size());
    double ss = 0.0;
    for (double x : v) ss += (x - mean) * (x - mean);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double rank = 0.9 * static_cast<double>(v.size() - 1);
    const auto k = static_cast<std::size_t>(rank);
    const double p90 = sorted[k] + (rank - static_cast<double>(k)) * (sorted[k + 1] - sorted[k]);
    const Spread s = spread(v);
    EXPECT_DOUBLE_EQ(s.mean, mean);
    EXPECT_DOUBLE_EQ(s.std, std::sqrt(ss / static_cast<double>(v.size())));
    EXPECT_EQ(s.worst, worst);
    EXPECT_DOUBLE_EQ(s.p90, p90);
    // The mean of the seed costs is the (mean-aggregated) cost.
    EXPECT_DOUBLE_EQ(spread(report->seed_costs).mean, report->cost);
  }
}

// ---------------------------------------------------------------------------------------------
// Scenario lists: minimax, validation scenarios and the worsenings

// short_gps with another radar bias: a variant of the list "good on every bias".
DoubleIntegratorScenario short_gps_with_bias(double bias) {
  DoubleIntegratorScenario s = short_gps();
  s.velocity_sensor.bias = bias;
  std::erase_if(s.uncertain,
                [](const UncertainNumber& u) { return u.path == "velocity_sensor.bias"; });
  return s;
}

// One evaluation of `c` on `scenario`, as tune()'s own evaluators see it.
CostReport evaluated(const Scenario& scenario, const Candidate& c, const TuningSpec& spec,
                     SeedRole role = SeedRole::kTraining) {
  const Evaluator e(scenario, c, DesignTolerances{}, spec, 1);
  return e.evaluate(c, role, Part::kAll);
}

TEST(TuningScenarios, TheCostOverAListIsTheMeanOrTheWorstOfTheScenariosCosts) {
  TuningSpec spec = small_spec(2, 1);
  spec.max_evaluations = 1;  // the start only: the costs below are of one known candidate
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 100.0, true},
                     {Quantity::kK3, std::nullopt, 1.0, 100.0, true}};
  TuneOptions options;
  options.threads = 1;
  options.training_scenarios = {{"bias -5 mm/s", short_gps_with_bias(-0.005)},
                                {"bias 0", short_gps_with_bias(0.0)}};
  const Candidate start = paper();
  const double own = evaluated(short_gps(), start, spec).cost;
  const double minus = evaluated(short_gps_with_bias(-0.005), start, spec).cost;
  const double zero = evaluated(short_gps_with_bias(0.0), start, spec).cost;
  // The three differ, so neither combination below can hold by accident.
  ASSERT_NE(own, minus);
  ASSERT_NE(own, zero);

  spec.scenario_aggregation = ScenarioAggregation::kMean;
  const TuneResult mean = tune(short_gps(), start, DesignTolerances{}, spec, options);
  EXPECT_TRUE(mean.decoupled);  // the mean of sums is still the sum of means
  EXPECT_NEAR(mean.initial_cost, (own + minus + zero) / 3.0, 1e-12 * own);
  // Every scenario's seeds are in the report, in list order.
  EXPECT_EQ(mean.initial_training.runs.size(), 6u);

  spec.scenario_aggregation = ScenarioAggregation::kWorst;
  const TuneResult worst = tune(short_gps(), start, DesignTolerances{}, spec, options);
  EXPECT_FALSE(worst.decoupled);  // the worst of sums is not the sum of the parts' worsts
  EXPECT_EQ(worst.initial_cost, std::max({own, minus, zero}));
  // The constraints of the other scenarios are named after them.
  EXPECT_NE(std::find_if(worst.constraint_ids.begin(), worst.constraint_ids.end(),
                         [](const std::string& id) { return id.starts_with("bias 0/"); }),
            worst.constraint_ids.end());

  // Each training scenario's outcome, the one tuned on first (its name is the caller's).
  ASSERT_EQ(worst.scenarios.size(), 3u);
  EXPECT_EQ(worst.scenarios[0].name, "");
  EXPECT_EQ(worst.scenarios[1].name, "bias -5 mm/s");
  for (const ScenarioOutcome& o : worst.scenarios) {
    EXPECT_TRUE(o.training);
    EXPECT_FALSE(o.flight);
    EXPECT_EQ(o.before.runs.size(), 1u);  // the validation seeds
  }
  EXPECT_EQ(worst.scenarios[2].before.cost,
            evaluated(short_gps_with_bias(0.0), worst.initial, spec, SeedRole::kValidation).cost);
}

TEST(TuningScenarios, AValidationScenarioComparesTheStartAndTheTunedSetOnItsSeeds) {
  auto flight = std::get<QuadrotorScenario>(presets::load_scenario("paper-flight"));
  flight.duration_s = 20.0;
  flight.settle_after_s = 10.0;
  TuningSpec spec = small_spec(1, 2);
  spec.max_evaluations = 10;
  spec.parameters = {{Quantity::kK1, std::nullopt, 0.01, 100.0, true}};
  TuneOptions options;
  options.threads = 2;
  options.validation_scenarios = {{"flight", flight}};
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, options);
  ASSERT_EQ(r.scenarios.size(), 2u);
  const ScenarioOutcome& o = r.scenarios[1];
  EXPECT_EQ(o.name, "flight");
  EXPECT_FALSE(o.training);
  EXPECT_TRUE(o.flight);
  EXPECT_TRUE(o.skipped.empty());
  ASSERT_EQ(o.after.runs.size(), 2u);
  // The flight is scored with the flight weights, on the validation seeds.
  EXPECT_EQ(o.before.cost, evaluated(flight, r.initial, spec, SeedRole::kValidation).cost);
  EXPECT_EQ(o.after.cost, evaluated(flight, r.tuned, spec, SeedRole::kValidation).cost);
  const RunMetrics& run = o.before.runs.front();
  const ObjectiveWeights& w = spec.objective.flight_weights;
  EXPECT_NEAR(o.before.seed_costs.front(),
              w.position_rms * run.position_rms + w.tracking_rms * run.tracking_rms +
                  w.uncertainty_rms * run.uncertainty_rms,
              1e-12);
  EXPECT_EQ(r.worse, worsenings(r.scenarios, spec.objective));

  // A control gain does not act on the open loop: that scenario is skipped, not misjudged.
  TuningSpec gains = small_spec(1, 1);
  gains.max_evaluations = 3;
  gains.parameters = {{Quantity::kKp1, std::nullopt, 1.0, 5.0, true}};
  gains.constraints.warnings = false;
  TuneOptions back;
  back.threads = 2;
  back.validation_scenarios = {{"open loop", short_gps()}};
  const TuneResult g = tune(flight, paper(), DesignTolerances{}, gains, back);
  ASSERT_EQ(g.scenarios.size(), 2u);
  EXPECT_EQ(g.scenarios[1].skipped, "no free parameter acts on it");
  EXPECT_TRUE(g.scenarios[1].before.runs.empty());
}

TEST(TuningScenarios, WorseningsAreTheMeansThatGrewByMoreThanTheTolerance) {
  const auto report = [](double cost, double position, double tracking, bool diverged) {
    CostReport r;
    r.cost = cost;
    for (int i = 0; i < 2; ++i) {
      RunMetrics m;
      // Two seeds around the mean: the mean, not one seed, is compared.
      m.position_rms = position * (i == 0 ? 0.5 : 1.5);
      m.tracking_rms = tracking;
      m.uncertainty_rms = 1.0;
      m.diverged = diverged && i == 1;
      r.runs.push_back(m);
      r.seed_costs.push_back(cost);
    }
    return r;
  };
  Objective objective;  // open loop: position_rms and uncertainty_rms weighted
  objective.flight_weights.tracking_rms = 0.0;  // a flight's tracking counts all the same
  std::vector<ScenarioOutcome> outcomes(4);
  outcomes[0] = {"open", true, false, report(1.0, 1.0, 5.0, false), report(1.0, 1.02, 9.0, false),
                 {}};
  outcomes[1] = {
      "flight", false, true, report(1.0, 1.0, 1.0, false), report(1.005, 1.005, 1.02, true), {}};
  outcomes[2] = {"skipped", false, false, {}, {}, "no free parameter acts on it"};
  outcomes[3] = {"better", false, false, report(2.0, 2.0, 0.0, true), report(1.0, 1.0, 0.0, false),
                 {}};
  const std::vector<Worsening> w = worsenings(outcomes, objective);
  ASSERT_EQ(w.size(), 3u);
  // +2 % position on the open loop; its tracking (not weighted, not a flight) does not count.
  EXPECT_EQ(w[0].scenario, "open");
  EXPECT_EQ(w[0].metric, "position_rms");
  EXPECT_DOUBLE_EQ(w[0].before, 1.0);
  EXPECT_DOUBLE_EQ(w[0].after, 1.02);
  // The flight: +0.5 % cost and position are within the tolerance, +2 % tracking is not, and a
  // run that diverged after and not before.
  EXPECT_EQ(w[1].scenario, "flight");
  EXPECT_EQ(w[1].metric, "tracking_rms");
  EXPECT_EQ(w[2].metric, "diverged_runs");
  EXPECT_EQ(w[2].before, 0.0);
  EXPECT_EQ(w[2].after, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Held-out acceptance

// The search's own result of sub-problem `sr`: the start with its parameters at summary.x.
Candidate search_result(const SubProblemResult& sr, const Candidate& start) {
  Candidate c = start;
  for (std::size_t j = 0; j < sr.parameters.size(); ++j) {
    const FreeParameter& p = sr.parameters[j];
    const double x = sr.summary.x[j];
    set(c.estimators, c.control, p, std::clamp(p.log_scale ? std::exp(x) : x, p.lower, p.upper));
  }
  return c;
}

TEST(TuningHeldOut, EachSearchIsKeptOnlyWhenItsValidationChangeBeatsTwoStandardErrors) {
  TuningSpec spec = small_spec(3, 4);
  spec.max_evaluations = 25;
  const TuneResult r = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 2});
  ASSERT_EQ(r.sub_problems.size(), 2u);
  for (const SubProblemResult& sr : r.sub_problems) {
    SCOPED_TRACE(std::string(to_string(sr.part)));
    const HeldOut& h = sr.held_out;
    ASSERT_TRUE(h.checked);
    // The paired change, computed here from the search's result and the start.
    const Candidate result = search_result(sr, r.initial);
    const Evaluator e(short_gps(), r.initial, DesignTolerances{}, spec, 1);
    const CostReport before = e.evaluate(r.initial, SeedRole::kValidation, sr.part);
    const CostReport after = e.evaluate(result, SeedRole::kValidation, sr.part);
    std::vector<double> d;
    for (std::size_t i = 0; i < before.seed_costs.size(); ++i) {
      d.push_back(after.seed_costs[i] - before.seed_costs[i]);
    }
    ASSERT_EQ(d.size(), 4u);
    double mean = 0.0;
    for (double x : d) mean += x / 4.0;
    double ss = 0.0;
    for (double x : d) ss += (x - mean) * (x - mean);
    const double se = std::sqrt(ss / 3.0) / 2.0;
    EXPECT_NEAR(h.mean_change, mean, 1e-12 * (std::fabs(mean) + 1e-12));
    EXPECT_NEAR(h.standard_error, se, 1e-12 * (se + 1e-12));
    // Kept when better beyond the noise (the start of this preset meets the constraints the
    // result does, so the exception does not arise), else every parameter back at the start.
    const bool better = mean < -kHeldOutMargin * se;
    EXPECT_EQ(h.kept_start, !better) << h.reason;
    for (const FreeParameter& p : sr.parameters) {
      const Candidate& expected = h.kept_start ? r.initial : result;
      EXPECT_EQ(get(r.tuned.estimators, r.tuned.control, p),
                get(expected.estimators, expected.control, p))
          << to_string(p.quantity);
    }
  }
  // Both branches on this run: the corrector's search on 3 seeds of 20 s fitted them and is
  // worse on the held-out four (+0.16 +- 0.06 per run), the observer's is better.
  EXPECT_TRUE(r.sub_problems[0].held_out.kept_start);
  EXPECT_FALSE(r.sub_problems[1].held_out.kept_start);
}

TEST(TuningHeldOut, NotCheckedWithOneValidationSeedOrAnAggregationOtherThanTheMean) {
  TuningSpec spec = small_spec(2, 1);
  spec.max_evaluations = 8;
  spec.parameters = {{Quantity::kK3, std::nullopt, 1.0, 100.0, true}};
  const TuneResult one = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 1});
  ASSERT_EQ(one.sub_problems.size(), 1u);
  EXPECT_FALSE(one.sub_problems[0].held_out.checked);
  EXPECT_EQ(get(one.tuned.estimators, one.tuned.control, spec.parameters[0]),
            get(search_result(one.sub_problems[0], one.initial).estimators, one.initial.control,
                spec.parameters[0]));

  spec.validation_seeds = 3;
  spec.objective.aggregation = Aggregation::kWorst;
  const TuneResult worst = tune(short_gps(), paper(), DesignTolerances{}, spec, {.threads = 1});
  EXPECT_FALSE(worst.sub_problems[0].held_out.checked);
}

}  // namespace
}  // namespace decotune::tuning
