// The workbench's data: what the window and `decotune plot` draw, against the simulator's own
// metrics, the quasi-linear models' closed forms and the discrete-time chatter's scaling law.
#include "decotune/workbench/workbench.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::workbench {
namespace {

Request paper_request() {
  const presets::Preset p = presets::load_preset("paper");
  Request r;
  r.estimators = p.estimators;
  r.tolerances = p.tolerances;
  r.scenario = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  r.corrector_amplitude = p.tolerances.corrector_amplitude;
  r.observer_amplitude = p.tolerances.observer_amplitude;
  return r;
}

double rms_after(const Trace& tr, const std::vector<double>& a, const std::vector<double>& b,
                 double t0) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    if (tr.t[i] >= t0 - 1e-9) {
      sum += (a[i] - b[i]) * (a[i] - b[i]);
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

/// Slope of log(y) against log(x) between the first and last points.
double log_slope(const std::vector<double>& x, const std::vector<double>& y) {
  return std::log(y.back() / y.front()) / std::log(x.back() / x.front());
}

// The trace holds every estimator sample, and the error figures made from it are the
// simulator's own: the RMS over the metrics window equals Metrics' to rounding (the same sums
// in the same order, so 1e-12 relative).
TEST(Workbench, TraceReproducesTheSimulatorsMetricsIncludingTheKalmanBaseline) {
  const Request r = paper_request();
  const LiveResult live = compute_live(r);
  ASSERT_EQ(live.simulation.status, SimulationStatus::kCompleted);
  const Trace& tr = live.trace;
  EXPECT_EQ(static_cast<std::int64_t>(tr.t.size()), live.simulation.estimator_steps);
  for (const auto* v :
       {&tr.x1, &tr.y1, &tr.xh1, &tr.kf1, &tr.x2, &tr.y2, &tr.xh2, &tr.kf2, &tr.sigma, &tr.xh4}) {
    EXPECT_EQ(v->size(), tr.t.size());
  }
  const Metrics& m = live.simulation.metrics;
  const double t0 = r.scenario.settle_after_s;
  EXPECT_NEAR(rms_after(tr, tr.xh1, tr.x1, t0), m.position_error.rms(),
              1e-12 * m.position_error.rms());
  EXPECT_NEAR(rms_after(tr, tr.xh4, tr.sigma, t0), m.uncertainty_error.rms(),
              1e-12 * m.uncertainty_error.rms());
  EXPECT_NEAR(rms_after(tr, tr.kf1, tr.x1, t0), m.baseline_position_error.rms(),
              1e-12 * m.baseline_position_error.rms());
  EXPECT_EQ(live.channel, Channel::kX);
}

TEST(Workbench, WithoutABaselineTheKalmanCurvesAreAbsent) {
  Request r = paper_request();
  r.scenario.baseline.reset();
  const LiveResult live = compute_live(r);
  for (double v : live.trace.kf1) EXPECT_TRUE(std::isnan(v));
  for (const char* id : {"time-response", "estimate-errors"}) {
    for (const Curve& c : make_figure(id, live, nullptr).curves) {
      EXPECT_EQ(c.label.find("Kalman"), std::string::npos) << id;
    }
  }
}

// Natural frequency against amplitude follows the closed forms of section 4.2 exactly:
// corrector w_c = sqrt(a0) with a0 ~ A^(rho - 1), so the log-log slope is (rho - 1)/2;
// observer w_o = sqrt(b0) with b0 ~ A_o^(alpha_o - 1), slope (alpha_o - 1)/2, and its damping
// does not depend on A_o. The figure's design-amplitude marker sits on the curves' values.
TEST(Workbench, NaturalFrequencyAndDampingFollowTheQuasiLinearClosedForms) {
  const Request r = paper_request();
  const LiveResult live = compute_live(r);
  const auto& amp = live.analysis.map_amplitude;
  const CorrectorParams& c = r.estimators[Channel::kX].corrector;
  const ObserverParams& o = r.estimators[Channel::kX].observer;
  EXPECT_NEAR(log_slope(amp, live.corrector_omega_n), (c.rho() - 1.0) / 2.0, 1e-12);
  EXPECT_NEAR(log_slope(amp, live.observer_omega_n), (o.alpha_o - 1.0) / 2.0, 1e-12);
  for (double z : live.observer_zeta) EXPECT_NEAR(z, live.observer_zeta.front(), 1e-12);

  const Figure wn = make_figure("natural-frequency", live, nullptr);
  ASSERT_EQ(wn.curves.size(), 3u);
  EXPECT_TRUE(wn.log_x && wn.log_y);
  const Curve& marker = wn.curves[2];
  EXPECT_EQ(marker.style, CurveStyle::kDots);
  EXPECT_DOUBLE_EQ(marker.y[0],
                   analysis::corrector_at_amplitude(c, r.corrector_amplitude).natural_frequency());
  EXPECT_DOUBLE_EQ(marker.y[1],
                   analysis::observer_quasi_linear(o, r.observer_amplitude).natural_frequency());
}

// The Bode figures are the analysis' four paths at the requested amplitudes: moving the
// amplitude moves the corrector's corner, as a0 ~ A^(rho - 1) says.
TEST(Workbench, BodeFiguresFollowTheRequestedAmplitude) {
  Request r = paper_request();
  const LiveResult at1 = compute_live(r);
  r.corrector_amplitude = 0.01;
  const LiveResult at001 = compute_live(r);
  const Figure mag = make_figure("bode-magnitude", at001, nullptr);
  ASSERT_EQ(mag.curves.size(), 4u);
  EXPECT_TRUE(mag.log_x);
  EXPECT_EQ(mag.curves[0].y, at001.analysis.y1_to_xh1.magnitude_db);
  const double ratio =
      at001.analysis.corrector.natural_frequency() / at1.analysis.corrector.natural_frequency();
  const double rho = r.estimators[Channel::kX].corrector.rho();
  EXPECT_NEAR(std::log(ratio), (rho - 1.0) / 2.0 * std::log(0.01), 1e-12);
}

// Describing function against simulation: the discrete estimator, stepped by the set's scheme
// at Ts, against its quasi-linear model at the error amplitudes the simulation measured. With
// the paper's semi-implicit set both agree closely: the observer within 0.8 dB over the grid
// (0.66 dB measured at its resonance, 7-15 rad/s: backward Euler's numerical damping there is
// of order w Ts / 2 = 5%, which lowers a peak of zeta_o = 0.45 by about that), and the corrector
// within 0.1 dB at about -280 dB (its near-relay velocity term, alpha_c = 0.1, holds xh2 to y2 = 0,
// so xh1 does not follow y1 at all: the estimate is the velocity integrated). Run as RK4 instead,
// the same corrector chatters at Ts and its simulated gain rises 200 dB above the model: the figure
// shows what the scheme does, not only the model.
TEST(Workbench, DescribingFunctionModelAgainstIdentification) {
  Request r = paper_request();
  ASSERT_EQ(r.estimators.discretisation, Discretisation::kSemiImplicit);
  const auto paper = compute_extended(r);
  ASSERT_TRUE(paper.has_value());
  ASSERT_EQ(paper->corrector.size(), static_cast<std::size_t>(r.identification_points));
  ASSERT_EQ(paper->observer.size(), static_cast<std::size_t>(r.identification_points));
  for (const IdentificationPoint& p : paper->observer) {
    EXPECT_NEAR(p.identified_gain_db, p.predicted_gain_db, 0.8) << p.frequency_rad_s;
  }
  for (const IdentificationPoint& p : paper->corrector) {
    EXPECT_NEAR(p.identified_gain_db, p.predicted_gain_db, 0.1) << p.frequency_rad_s;
    EXPECT_LT(p.identified_gain_db, -250.0) << p.frequency_rad_s;
    EXPECT_LT(p.frequency_rad_s, M_PI / r.estimators.sample_period_s / 3.0 * (1 + 1e-12));
  }
  r.estimators.discretisation = Discretisation::kRk4;
  const auto rk4 = compute_extended(r);
  ASSERT_TRUE(rk4.has_value());
  for (const IdentificationPoint& p : rk4->corrector) {
    EXPECT_GT(p.identified_gain_db - p.predicted_gain_db, 20.0) << p.frequency_rad_s;
  }
}

// The rule cache gives the rules analysis::check() gives, whether channels are computed,
// shared with an identical channel, or reused from the previous computation; after an edit of
// channel y only y's rules are recomputed.
TEST(Workbench, RuleCacheGivesTheRulesOfCheck) {
  Request r = paper_request();
  const auto expect_same = [](const analysis::CheckReport& a, const analysis::CheckReport& b) {
    ASSERT_EQ(a.rules.size(), b.rules.size());
    for (std::size_t i = 0; i < a.rules.size(); ++i) {
      EXPECT_EQ(a.rules[i].id, b.rules[i].id);
      EXPECT_EQ(a.rules[i].channel, b.rules[i].channel);
      EXPECT_EQ(a.rules[i].passed, b.rules[i].passed);
      EXPECT_EQ(a.rules[i].value, b.rules[i].value) << a.rules[i].id;
      EXPECT_EQ(a.rules[i].hint, b.rules[i].hint);
    }
    ASSERT_EQ(a.exponents.size(), b.exponents.size());
    ASSERT_EQ(a.left_out.size(), b.left_out.size());
    for (std::size_t i = 0; i < a.left_out.size(); ++i) {
      EXPECT_EQ(a.left_out[i].channel, b.left_out[i].channel);
      EXPECT_EQ(a.left_out[i].rule_ids, b.left_out[i].rule_ids);
      EXPECT_EQ(a.left_out[i].reason, b.left_out[i].reason);
    }
  };
  const analysis::RuleContext ctx = analysis::rule_context(r.scenario);
  RuleCache cache;
  expect_same(compute_live(r, &cache).check, analysis::check(r.estimators, r.tolerances, ctx));
  const int hits = cache.hits();
  r.estimators[Channel::kY].corrector.k2 *= 2.0;
  expect_same(compute_live(r, &cache).check, analysis::check(r.estimators, r.tolerances, ctx));
  // x, z and the angles unchanged: at least 4 of the 6 channels came from the cache.
  EXPECT_GE(cache.hits() - hits, 4);
  // The paper's channels share their parameters, but the scenario's rules hold on the
  // scenario's kind of channel only (x: positions): the angles are left out of them, and an
  // entry of one kind never serves the other, from the same cache or with the scenario moved to
  // an attitude channel.
  EXPECT_EQ(analysis::check(r.estimators, r.tolerances, ctx).left_out.size(), 3u);
  r.scenario.channel = Channel::kTheta;
  const analysis::RuleContext on_theta = analysis::rule_context(r.scenario);
  expect_same(compute_live(r, &cache).check,
              analysis::check(r.estimators, r.tolerances, on_theta));
  EXPECT_EQ(compute_live(r, &cache).check.left_out.front().channel, Channel::kX);
}

// Forward Euler's period-2 band is 2 lambda with lambda = (Ts c / 2)^(1/(1 - a)): on the sweep
// its log-log slope against Ts is 1/(1 - alpha_c) exactly. The semi-implicit scheme has no
// period-2 orbit, so that curve is left out of its figure.
TEST(Workbench, ChatterSweepFollowsThePeriodTwoScalingLaw) {
  Request r = paper_request();
  r.estimators.discretisation = Discretisation::kForwardEuler;
  const auto x = compute_extended(r);
  ASSERT_TRUE(x.has_value());
  const ChatterSweep& c = x->chatter;
  ASSERT_EQ(c.ts.size(), static_cast<std::size_t>(r.chatter_points));
  EXPECT_NEAR(c.ts.front(), r.estimators.sample_period_s / 10, 1e-15);
  EXPECT_NEAR(c.ts.back(), r.estimators.sample_period_s * 10, 1e-13);
  const double alpha = r.estimators[Channel::kX].corrector.alpha_c;
  EXPECT_NEAR(log_slope(c.ts, c.predicted), 1.0 / (1.0 - alpha), 1e-9);

  r.estimators.discretisation = Discretisation::kSemiImplicit;
  const auto si = compute_extended(r);
  ASSERT_TRUE(si.has_value());
  for (double v : si->chatter.predicted) EXPECT_TRUE(std::isnan(v));
  // The semi-implicit step contracts: the simulated band is rounding (under 1e-12 m/s) at
  // every Ts, so the figure draws only the tolerance and the set's Ts, and says so.
  for (double v : si->chatter.simulated) EXPECT_LT(v, 1e-12);
  const Figure f = make_figure("chatter", compute_live(r), &*si);
  ASSERT_EQ(f.curves.size(), 2u);
  EXPECT_EQ(f.curves[0].label, "tolerance chatter_max");
  // The set's Ts is still marked: a decade either side of the lone tolerance level.
  EXPECT_EQ(f.curves[1].x[0], r.estimators.sample_period_s);
  EXPECT_DOUBLE_EQ(f.curves[1].y[1] / f.curves[1].y[0], 100.0);
  EXPECT_NE(f.title.find("none above 1e-12"), std::string::npos);
}

TEST(Workbench, ExtendedStageStopsWhenCancelled) {
  const std::atomic<bool> cancel{true};
  EXPECT_FALSE(compute_extended(paper_request(), &cancel).has_value());
}

// Every figure has curves with equal x and y lengths; the extended ones are empty without the
// extended stage; an unknown id is refused.
TEST(Workbench, EveryFigureIsWellFormed) {
  const Request r = paper_request();
  const LiveResult live = compute_live(r);
  const auto x = compute_extended(r);
  ASSERT_TRUE(x.has_value());
  std::set<std::string> seen;
  for (const std::string& id : figure_ids()) {
    const Figure f = make_figure(id, live, &*x);
    EXPECT_EQ(f.id, id);
    EXPECT_FALSE(f.title.empty());
    EXPECT_FALSE(f.x_label.empty());
    EXPECT_FALSE(f.y_label.empty());
    ASSERT_FALSE(f.curves.empty()) << id;
    for (const Curve& c : f.curves) {
      EXPECT_EQ(c.x.size(), c.y.size()) << id << " " << c.label;
      EXPECT_FALSE(c.x.empty()) << id << " " << c.label;
      EXPECT_TRUE(seen.insert(id + "/" + c.label).second) << "duplicate label " << c.label;
    }
    if (needs_extended(id)) {
      EXPECT_TRUE(make_figure(id, live, nullptr).curves.empty()) << id;
    }
  }
  EXPECT_THROW(make_figure("nyquist", live, nullptr), std::invalid_argument);
}

TEST(Workbench, OverlayMarksTheComparedCurvesAndTagsBoth) {
  Request r = paper_request();
  const Figure a = make_figure("uncertainty", compute_live(r), nullptr);
  r.estimators[Channel::kX].observer.k3 *= 4.0;
  const Figure b = make_figure("uncertainty", compute_live(r), nullptr);
  const Figure o = overlay(a, b, "paper", "tuned");
  ASSERT_EQ(o.curves.size(), a.curves.size() + b.curves.size());
  for (std::size_t i = 0; i < o.curves.size(); ++i) {
    const bool compared = i >= a.curves.size();
    EXPECT_EQ(o.curves[i].compared, compared);
    const std::string& src = compared ? b.curves[i - a.curves.size()].label : a.curves[i].label;
    EXPECT_EQ(o.curves[i].label, src + (compared ? " (tuned)" : " (paper)"));
  }
  EXPECT_NE(o.curves[0].y, o.curves[a.curves.size()].y);  // xh4 moved with k3
  EXPECT_EQ(overlay(a, b, "", "tuned").curves[0].label, a.curves[0].label);
}

TEST(Workbench, RefusesWhatItCannotCompute) {
  Request r = paper_request();
  r.corrector_amplitude = 0.0;
  EXPECT_THROW(compute_live(r), std::invalid_argument);
  r = paper_request();
  r.observer_amplitude = std::nan("");
  EXPECT_THROW(compute_live(r), std::invalid_argument);
  r = paper_request();
  r.estimators[Channel::kX].corrector.k1 = 0.0;
  EXPECT_THROW(compute_live(r), std::invalid_argument);
  r = paper_request();
  r.scenario.duration_s = -1.0;
  EXPECT_THROW(compute_live(r), std::invalid_argument);
}

// A short Ts keeps the metrics exact but thins the trace to kMaxTraceSamples (every n-th
// sample), and a run too long for an edit is refused with the reason, before any work.
TEST(Workbench, LongRunsAreThinnedOrRefused) {
  Request r = paper_request();
  r.estimators.sample_period_s = 1e-4;  // 600001 samples
  const LiveResult live = compute_live(r);
  EXPECT_LE(live.trace.t.size(), kMaxTraceSamples);
  EXPECT_GT(live.trace.t.size(), kMaxTraceSamples / 2);
  const SimulationResult direct = simulate(r.scenario, r.estimators);
  EXPECT_EQ(live.simulation.metrics.position_error.rms(), direct.metrics.position_error.rms());
  EXPECT_EQ(live.simulation.estimator_steps, direct.estimator_steps);

  r.estimators.sample_period_s = 1e-6;
  try {
    compute_live(r);
    FAIL() << "a run of 6e7 estimator steps was computed";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sample_period_s"), std::string::npos) << what;
    EXPECT_NE(what.find("at most 1e+07"), std::string::npos) << what;
  }
}

TEST(Workbench, SameRequestSameResult) {
  const Request r = paper_request();
  const LiveResult a = compute_live(r);
  const LiveResult b = compute_live(r);
  EXPECT_EQ(a.trace.xh1, b.trace.xh1);
  EXPECT_EQ(a.trace.xh4, b.trace.xh4);
  EXPECT_EQ(a.trace.kf1, b.trace.kf1);  // finite: gps-large-error runs the baseline
  EXPECT_EQ(a.check.rules.size(), b.check.rules.size());
}

}  // namespace
}  // namespace decotune::workbench
