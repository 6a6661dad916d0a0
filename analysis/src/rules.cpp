#include "decotune/analysis/rules.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/pass_through.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/engine/number_format.hpp"

namespace decotune::analysis {

std::string_view to_string(Severity s) noexcept {
  return s == Severity::kError ? "error" : "warning";
}

RuleContext rule_context(const DoubleIntegratorScenario& s) {
  RuleContext c;
  c.scenario_channel = s.channel;
  c.l_d = s.measurement_error.bound_m;
  // L_p bounds the acceleration x2' = h + sigma: the appendix's e2' = xh2' - x2' (its x2'' is a
  // typo; the paper says the acceleration is bounded).
  c.l_p = value_bound(s.known_input) + value_bound(s.uncertainty);
  c.position_noise_std = s.position_sensor.noise.standard_deviation();
  c.position_rate_hz = s.position_sensor.rate_hz;
  c.velocity_noise_std = s.velocity_sensor.noise.standard_deviation();
  c.velocity_rate_hz = s.velocity_sensor.rate_hz;
  c.velocity_noise = s.velocity_sensor.noise;
  c.position_error = s.measurement_error;
  c.window_start_s = std::min(s.settle_after_s, s.duration_s);
  c.window_end_s = s.duration_s;
  // RMS of d: each component's mean square (a drift's over the clamp), at most L_d.
  using K = ErrorComponent::Kind;
  double d2 = 0.0;
  for (const ErrorComponent& e : s.measurement_error.components) {
    switch (e.kind) {
      case K::kConstant:
      case K::kStep:
        d2 += e.value * e.value;
        break;
      case K::kSine:
        d2 += 0.5 * e.amplitude * e.amplitude;
        break;
      case K::kDrift:
        d2 += c.l_d * c.l_d / 3.0;
        break;
      case K::kJumps:
        d2 += e.amplitude * e.amplitude / 3.0;
        break;
      case K::kGaussMarkov:
        d2 += e.std * e.std;
        break;
    }
  }
  if (c.l_d > 0.0) d2 = std::min(d2, c.l_d * c.l_d);
  const double n1 = c.position_noise_std;
  c.position_error_std = std::sqrt(d2 + (std::isfinite(n1) ? n1 * n1 : 0.0));
  return c;
}

bool scenario_rules_apply(Channel channel, const RuleContext& ctx) noexcept {
  return !ctx.scenario_channel || is_angular(*ctx.scenario_channel) == is_angular(channel);
}

std::optional<LeftOutRules> left_out_rules(Channel channel, const RuleContext& ctx) {
  if (scenario_rules_apply(channel, ctx)) return std::nullopt;
  LeftOutRules l{channel, {}, {}};
  for (std::string_view id : kScenarioRuleIds) l.rule_ids.emplace_back(id);
  l.reason = "the scenario's channel " + std::string(to_string(*ctx.scenario_channel)) + " is in " +
             std::string(position_unit(*ctx.scenario_channel)) + ", channel " +
             std::string(to_string(channel)) + " in " + std::string(position_unit(channel));
  return l;
}

double passed_noise_low_pass(double a0, double a1, double std, double rate_hz) {
  return passed_noise_scaled(a0, a0, a1, std, rate_hz);
}

double passed_noise_scaled(double c, double a0, double a1, double std, double rate_hz) {
  // One-sided density 2 std^2 / rate (per Hz) times int_0^inf |c / ((jw)^2 + a1 jw + a0)|^2 df
  // = c^2 / (4 a1 a0). Square roots taken apart so a1 a0 cannot overflow to a false zero.
  return std * std::fabs(c) / std::sqrt(2.0 * a1 * rate_hz) / std::sqrt(a0);
}

double passed_noise_band_pass(double b0, double b1, double std, double rate_hz) {
  // int_0^inf |b0 jw / ((jw)^2 + b1 jw + b0)|^2 df = b0^2 / (4 b1).
  return std * b0 / std::sqrt(2.0 * b1 * rate_hz);
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool compare(double value, const std::string& relation, double threshold) {
  if (relation == ">") return value > threshold;
  if (relation == ">=") return value >= threshold;
  if (relation == "<") return value < threshold;
  return value <= threshold;
}

struct RuleList {
  Channel channel;
  std::vector<Rule> rules;
  void add(std::string id, double value, std::string relation, double threshold,
           std::string equation, Severity severity, std::string hint) {
    const bool ok = std::isfinite(value) && compare(value, relation, threshold);
    rules.push_back({std::move(id), channel, ok, value, std::move(relation), threshold,
                     std::move(equation), severity, std::move(hint)});
  }
  void range(const std::string& prefix, const char* name, double value, bool upper_too) {
    add(prefix + ".range." + name + (upper_too ? ".lower" : ""), value, ">", 0.0, "section 4.3",
        Severity::kError, std::string(name) + " must be > 0");
    if (upper_too) {
      add(prefix + ".range." + name + ".upper", value, "<", 1.0, "section 4.3", Severity::kError,
          std::string(name) + " must be < 1");
    }
  }
};

}  // namespace

std::vector<Rule> check_channel(const ChannelEstimators& e, Channel channel, Discretisation scheme,
                                double ts, const DesignTolerances& tol, const RuleContext& ctx,
                                const DiscreteFigures* discrete) {
  RuleList r{channel, {}};
  const CorrectorParams& c = e.corrector;
  const ObserverParams& o = e.observer;

  r.range("corrector", "k1", c.k1, false);
  r.range("corrector", "k2", c.k2, false);
  r.range("corrector", "alpha_c", c.alpha_c, true);
  r.range("corrector", "eps_c", c.eps_c, true);
  r.range("observer", "k3", o.k3, false);
  r.range("observer", "k4", o.k4, false);
  r.range("observer", "alpha_o", o.alpha_o, true);
  r.range("observer", "eps_o", o.eps_o, true);

  // s^2 + (k2 / eps_c^(2 alpha_c)) s + k1 is Hurwitz iff both coefficients are positive.
  r.add("corrector.hurwitz", std::min(c.k1, c.k2 / std::pow(c.eps_c, 2.0 * c.alpha_c)), ">", 0.0,
        "section 4.3: s^2 + (k2/eps_c^(2 alpha_c)) s + k1", Severity::kError,
        "make k1 and k2 positive");
  // k2^2 >= 4 eps_c^(4 alpha_c) k1, compared as its square root so huge gains cannot overflow.
  r.add("corrector.no_oscillation", c.k2,
        ">=", 2.0 * std::pow(c.eps_c, 2.0 * c.alpha_c) * std::sqrt(c.k1),
        "section 4.3: k2^2 >= 4 eps_c^(4 alpha_c) k1, as k2 >= 2 eps_c^(2 alpha_c) sqrt(k1)",
        Severity::kWarning, "raise k2 or lower k1");
  r.add("observer.hurwitz", std::min(o.k3, o.k4), ">", 0.0, "section 4.3: s^2 + k4 s + k3",
        Severity::kError, "make k3 and k4 positive");
  r.add("observer.no_oscillation", o.k4, ">=", 2.0 * std::sqrt(o.k3),
        "section 4.3: k4^2 >= 4 k3, as k4 >= 2 sqrt(k3)", Severity::kWarning,
        "raise k4 or lower k3");

  // The scenario's rules: its L_d, L_p and noise are in its channel's unit (m or rad).
  const bool scenario_applies = scenario_rules_apply(channel, ctx);
  const double rho = c.rho();
  const double delta_c = std::pow(2.0, 1.0 - rho) * c.k1 * std::pow(ctx.l_d, rho) + ctx.l_p;
  if (scenario_applies) {
    r.add("corrector.sensing_error", delta_c, "<=", tol.sensing_error_max,
          "eq. (62): delta_c = 2^(1-rho) k1 L_d^rho + L_p", Severity::kWarning,
          "lower k1 or alpha_c (or raise tolerances.sensing_error_max)");
  }

  // Filtering: the sensors' noise in the estimates, predicted at the operating point the
  // scenario sets (pass_through.hpp; docs/theory.md 7a).
  if (scenario_applies && c.k1 > 0 && c.k2 > 0 && c.eps_c > 0) {
    std::optional<CorrectorPassThrough> computed;
    const CorrectorPassThrough& pass =
        discrete && discrete->corrector_pass
            ? *discrete->corrector_pass
            : computed.emplace(corrector_pass_through(c, scheme, ts, ctx, tol.corrector_amplitude));
    r.add("corrector.filtering", pass.position_noise.value.value_or(kNaN),
          "<=", tol.position_noise_max,
          "docs/theory.md 7a: GPS noise n1 in xh1, " +
              std::string(to_string(pass.operating_point.regime)) + " corrector" +
              (scheme == Discretisation::kSemiImplicit ? "" : " (semi-implicit model)"),
          Severity::kWarning,
          "raise eps_c or alpha_c, or lower k1, to narrow the band (section 4.3, filtering)");
    r.rules.back().source = "predicted";
  }
  if (scenario_applies && o.k3 > 0 && o.k4 > 0 && o.eps_o > 0) {
    std::optional<Prediction> computed;
    const Prediction& pass =
        discrete && discrete->observer_pass
            ? *discrete->observer_pass
            : computed.emplace(observer_pass_through(o, ts, ctx, tol.observer_amplitude));
    r.add("observer.filtering", pass.value.value_or(kNaN), "<=", tol.uncertainty_noise_max,
          "section 4.2: noise n2 through b0 s/(s^2+b1 s+b0) at A_o", Severity::kWarning,
          "raise eps_o or alpha_o to narrow the band (section 4.3, filtering)");
    r.rules.back().source = "predicted";
  }

  // Discrete time: the chatter the firmware's Ts leaves in the corrector's velocity error.
  if (c.is_valid()) {
    const ChatterBand band =
        discrete ? *discrete->corrector_band : corrector_chatter(c, scheme, ts);
    std::ostringstream eq;
    eq << "docs/theory.md 4.1: 2 max|xh2 - y2| of the settled discrete corrector at Ts = " << ts
       << " s, " << to_string(scheme);
    if (band.orbit_band) {
      eq << " (orbit prediction " << *band.orbit_band << " m/s: "
         << (band.orbit_false_equilibrium
                 ? "false equilibrium"
                 : "period-" + std::to_string(band.orbit_period) + " orbit")
         << " of the tau map)";
    } else {
      eq << " (no attracting orbit of the tau map)";
    }
    r.add("corrector.chatter", band.simulated, "<=", tol.chatter_max, eq.str(), Severity::kWarning,
          "use the semi-implicit discretisation, shorten Ts, or raise alpha_c or eps_c");
    r.rules.back().source = "simulated";
  }
  if (o.is_valid()) {
    const double band = discrete ? discrete->observer_band : observer_chatter(o, scheme, ts);
    const double boundary =
        discrete ? discrete->observer_boundary : observer_quasi_linear_boundary(o, scheme, ts);
    std::ostringstream eq;
    eq << "docs/theory.md 4.4: discrete observer at Ts = " << ts << " s, " << to_string(scheme)
       << " (quasi-linear boundary " << 2.0 * boundary << " m/s)";
    r.add("observer.chatter", band, "<=", tol.chatter_max, eq.str(), Severity::kWarning,
          "use the semi-implicit discretisation, shorten Ts, or raise alpha_o or eps_o");
    r.rules.back().source = "simulated";
  }
  return r.rules;
}

void use_measured(Rule& rule, double measured, const std::string& how) {
  rule.value = measured;
  rule.passed = std::isfinite(measured) && compare(measured, rule.relation, rule.threshold);
  rule.source = "measured";
  rule.equation += "; measured: " + how;
}

bool CheckReport::passed() const {
  for (const Rule& r : rules) {
    if (!r.passed && r.severity == Severity::kError) return false;
  }
  return true;
}

bool CheckReport::passed_strict() const {
  for (const Rule& r : rules) {
    if (!r.passed) return false;
  }
  return true;
}

ExistenceExponents existence_exponents(const ChannelEstimators& e, Channel channel) {
  const double a = e.corrector.alpha_c;
  return {channel, a > 0.0 ? (6.0 - 3.0 * a) / a : std::numeric_limits<double>::infinity(), 1.0};
}

// The measured costs (docs/firmware.md section 6, test FirmwareCost.*): each operation's worst
// measured cost times 1.1 (powf, sqrtf) and the other work's bound from the measured steps with
// its per-evaluation slope times 1.25, rounded up; the other work bounds both builds, with powf
// and with deco_fast_powf.
const TargetTiming kAtmega2560{"atmega2560",
                               "ATmega2560 at 16 MHz",
                               "cycles",
                               "cycles under simavr",
                               16e6,
                               "",
                               6830.0,
                               615.0,
                               {{3460.0, 0.0}, {13700.0, 0.0}, {13200.0, 10800.0}},
                               {{3290.0, 0.0}, {13500.0, 0.0}, {5100.0, 8700.0}}};
const TargetTiming kCortexM4f{"cortex-m4f",
                              "Cortex-M4F",
                              "instructions",
                              "instructions under QEMU (cycles not modelled)",
                              168e6 / 2.0,
                              "assumed 168 MHz and 2 cycles per instruction, neither measured",
                              317.0,
                              8.0,
                              {{127.0, 0.0}, {327.0, 0.0}, {373.0, 228.0}},
                              {{119.0, 0.0}, {297.0, 0.0}, {142.0, 182.0}}};
const TargetTiming kHost{"host",
                         "build machine",
                         "ns",
                         "measured on the build machine",
                         1e9,
                         "",
                         24.5,
                         1.4,
                         {{27.5, 0.0}, {103.0, 0.0}, {73.8, 68.2}},
                         {{22.9, 0.0}, {121.0, 0.0}, {7.92, 45.7}}};

// deco_fast_powf's worst measured cost times 1.1, like powf's.
const TargetTiming kAtmega2560FastPow = [] {
  TargetTiming t = kAtmega2560;
  t.name = "ATmega2560 at 16 MHz with deco_fast_powf";
  t.pow = 2700.0;
  return t;
}();
const TargetTiming kCortexM4fFastPow = [] {
  TargetTiming t = kCortexM4f;
  t.name = "Cortex-M4F with deco_fast_powf";
  t.pow = 335.0;
  return t;
}();
const TargetTiming kHostFastPow = [] {
  TargetTiming t = kHost;
  t.name = "build machine with deco_fast_powf";
  t.pow = 46.0;
  return t;
}();

const TargetTiming* find_target(std::string_view id, bool fast_pow) noexcept {
  static constexpr std::array<const TargetTiming*, 3> kFastPow{&kAtmega2560FastPow,
                                                               &kCortexM4fFastPow, &kHostFastPow};
  for (std::size_t i = 0; i < kTargets.size(); ++i) {
    if (id == kTargets[i]->id) return fast_pow ? kFastPow[i] : kTargets[i];
  }
  return nullptr;
}

std::string target_ids() {
  std::string out;
  for (const TargetTiming* t : kTargets) out += (out.empty() ? "" : ", ") + std::string(t->id);
  return out;
}

// DECO_HALVINGS_MAX = 21: the corrector's solve evaluates G at most 21 + 2 = 23 times (two
// powf each) plus one aux (one powf); the observer's at most 22 times (one powf, one sqrtf) plus
// one aux (one powf), and the step one sqrtf more. Forward Euler: one right-hand side, RK4 four.
StepBound corrector_step_bound(Discretisation scheme) noexcept {
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return {0, 2, 0};
    case Discretisation::kRk4:
      return {0, 8, 0};
    case Discretisation::kSemiImplicit:
      break;
  }
  return {23, 2 * 23 + 1, 0};
}

StepBound observer_step_bound(Discretisation scheme) noexcept {
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return {0, 1, 1};
    case Discretisation::kRk4:
      return {0, 4, 4};
    case Discretisation::kSemiImplicit:
      break;
  }
  return {22, 22 + 1, 22 + 1};
}

namespace {

const StepCost& step_cost(const EstimatorCosts& c, Discretisation scheme) noexcept {
  switch (scheme) {
    case Discretisation::kForwardEuler:
      return c.forward_euler;
    case Discretisation::kRk4:
      return c.rk4;
    case Discretisation::kSemiImplicit:
      break;
  }
  return c.semi_implicit;
}

double worst(const TargetTiming& t, const StepCost& other, const StepBound& b) noexcept {
  return other.fixed + b.evaluations * other.per_evaluation + b.pow_calls * t.pow +
         b.sqrtf_calls * t.sqrtf;
}

}  // namespace

double corrector_step_worst(const TargetTiming& target, Discretisation scheme) noexcept {
  return worst(target, step_cost(target.corrector, scheme), corrector_step_bound(scheme));
}

double observer_step_worst(const TargetTiming& target, Discretisation scheme) noexcept {
  return worst(target, step_cost(target.observer, scheme), observer_step_bound(scheme));
}

double six_channel_step_s(const TargetTiming& target, Discretisation scheme) noexcept {
  return 6.0 * (corrector_step_worst(target, scheme) + observer_step_worst(target, scheme)) /
         target.units_per_second;
}

CheckReport check(const EstimatorSet& set, const DesignTolerances& tol, const RuleContext& ctx,
                  const TargetTiming* target_or_none) {
  CheckReport report;
  for (Channel ch : kAllChannels) {
    auto rules = check_channel(set[ch], ch, set.discretisation, set.sample_period_s, tol, ctx);
    report.rules.insert(report.rules.end(), rules.begin(), rules.end());
    report.exponents.push_back(existence_exponents(set[ch], ch));
    if (auto l = left_out_rules(ch, ctx)) report.left_out.push_back(std::move(*l));
  }
  if (target_or_none == nullptr) return report;
  // The set's own rule: the worst step of all six channels, from the proved bound, must fit in
  // kStepBudgetShare of Ts.
  const TargetTiming& target = *target_or_none;
  RuleList r{Channel::kX, {}};
  const double ts = set.sample_period_s;
  const double budget = kStepBudgetShare * ts;
  const double step = six_channel_step_s(target, set.discretisation);
  std::string fitting;
  for (Discretisation d :
       {Discretisation::kForwardEuler, Discretisation::kRk4, Discretisation::kSemiImplicit}) {
    if (six_channel_step_s(target, d) <= budget) {
      fitting += (fitting.empty() ? "" : ", ") + std::string(to_string(d));
    }
  }
  char hint[400];
  decotune::c_snprintf(
      hint, sizeof hint,
      "%s fits %.0f %% of Ts = %.3g s on the %s; %s needs Ts >= %.3g s (forward Euler "
      "%.3g s); or a faster flight computer",
      fitting.empty() ? "no scheme" : fitting.c_str(), 100.0 * kStepBudgetShare, ts, target.name,
      std::string(to_string(set.discretisation)).c_str(), step / kStepBudgetShare,
      six_channel_step_s(target, Discretisation::kForwardEuler) / kStepBudgetShare);
  std::string equation = "docs/firmware.md 6: worst six-channel " +
                         std::string(to_string(set.discretisation)) + " step on the " +
                         target.name + " from the proved bound, " + target.measured_how;
  if (*target.assumption != '\0') equation += ", " + std::string(target.assumption);
  char share[80];
  decotune::c_snprintf(share, sizeof share, "; %.0f %% of Ts", 100.0 * kStepBudgetShare);
  equation += share;
  r.add("firmware.step_time", step, "<=", budget, equation, Severity::kError, hint);
  report.rules.insert(report.rules.end(), r.rules.begin(), r.rules.end());
  return report;
}

}  // namespace decotune::analysis
