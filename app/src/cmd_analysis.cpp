// decotune df, analyze and check: describing functions, quasi-linear models and rule checks.
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/analysis/channel_analysis.hpp"
#include "decotune/analysis/describing_function.hpp"
#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/analysis/verification.hpp"
#include "decotune/engine/number_format.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {

namespace {

using nlohmann::json;
namespace an = decotune::analysis;

std::string fmt(const char* format, double v) {
  char buffer[64];
  decotune::c_snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

json bode_json(const an::Bode& b) {
  return {{"magnitude_db", b.magnitude_db}, {"phase_deg", b.phase_deg}};
}

/// The double-integrator scenario whose error bound, signals and sensors the rules read. The
/// rules have no reading of a quadrotor flight: one is refused, naming `flag` (where it came
/// from) and `what` (what the flag should have given).
const DoubleIntegratorScenario& rule_scenario(const presets::Scenario& s, const char* flag,
                                              const char* what) {
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&s)) return *di;
  throw UsageError(std::string(flag) + ": expected " + what +
                   " (the rules read its error bound, signals and sensors), got the " +
                   std::string(presets::plant_name(s)) + " scenario '" + presets::scenario_name(s) +
                   "'");
}

/// {"channel", "rules", "reason"} per channel whose scenario rules were not evaluated.
json left_out_json(const std::vector<an::LeftOutRules>& left_out) {
  json a = json::array();
  for (const an::LeftOutRules& l : left_out) {
    a.push_back({{"channel", to_string(l.channel)}, {"rules", l.rule_ids}, {"reason", l.reason}});
  }
  return a;
}

/// One line: which channels' scenario rules were not evaluated, and why (empty when none).
std::string left_out_line(const std::vector<an::LeftOutRules>& left_out,
                          const DoubleIntegratorScenario& scenario) {
  if (left_out.empty()) return {};
  const bool angle = is_angular(scenario.channel);
  std::string line = "  not evaluated on channel";
  for (const an::LeftOutRules& l : left_out) line.append(" ").append(to_string(l.channel));
  line.append(":");
  const std::vector<std::string>& ids = left_out.front().rule_ids;
  for (std::size_t i = 0; i < ids.size(); ++i) line.append(i == 0 ? " " : ", ").append(ids[i]);
  line.append(" (scenario '").append(scenario.name).append("' is channel ");
  line.append(to_string(scenario.channel)).append(", in ").append(position_unit(scenario.channel));
  line.append("; these channels are in ").append(angle ? "m" : "rad");
  line.append("; for them run decotune check --scenario FILE whose channel: is ");
  line.append(angle ? "x, y or z" : "psi, theta or phi").append(")\n");
  return line;
}

/// The scenario the rules read: the --scenario file or name when given, else the preset's own.
DoubleIntegratorScenario rules_scenario(const presets::Preset& preset, const std::string& flag) {
  if (flag.empty()) {
    return rule_scenario(preset.scenario, "--preset",
                         "a preset whose scenario is a double-integrator one");
  }
  return rule_scenario(presets::load_scenario(flag), "--scenario", "a double-integrator scenario");
}

}  // namespace

int run_df(const DfArgs& args, std::ostream& out) {
  // Both flags are required by the parser, so they are set here.
  if (!(std::isfinite(*args.alpha) && *args.alpha >= 0.0 && *args.alpha <= 1.0)) {
    throw UsageError("--alpha: expected a number in [0, 1], got " + text(*args.alpha));
  }
  require_positive(args.amplitude, "--amplitude", "a finite number > 0");
  const double omega = an::omega(*args.alpha);
  const double gain = an::describing_function_gain(*args.alpha, *args.amplitude);
  if (!std::isfinite(gain)) {
    throw UsageError(
        "--amplitude: expected an amplitude at which Omega A^(alpha-1) is a finite "
        "number, got " +
        text(*args.amplitude) + " (the gain overflows)");
  }
  if (args.json) {
    out << json{{"alpha", *args.alpha},
                {"amplitude", *args.amplitude},
                {"Omega", omega},
                {"gain", gain}}
               .dump(2)
        << '\n';
  } else {
    out << "describing function of sig(x, " << *args.alpha << ") at amplitude " << *args.amplitude
        << ":\n"
        << "  Omega(alpha) = " << fmt("%.15g", omega) << "\n"
        << "  N(A) = Omega A^(alpha - 1) = " << fmt("%.15g", gain) << "\n";
  }
  return kExitOk;
}

namespace {

json rule_json(const an::Rule& r) {
  return {{"id", r.id},
          {"channel", to_string(r.channel)},
          {"passed", r.passed},
          {"value", std::isfinite(r.value) ? json(r.value) : json(nullptr)},
          {"relation", r.relation},
          {"threshold", r.threshold},
          {"equation", r.equation},
          {"severity", an::to_string(r.severity)},
          {"hint", r.hint},
          {"source", r.source}};
}

}  // namespace

int run_analyze(const AnalyzeArgs& args, std::ostream& out) {
  require_positive(args.amplitude, "--amplitude", "a finite amplitude > 0");
  if (!args.channel.empty()) (void)parse_channel_flag(args.channel, "--channel");
  const presets::Preset preset = presets::load_preset(args.preset);
  const DoubleIntegratorScenario scenario = rules_scenario(preset, args.scenario);
  // The scenario's error bound, noise and operating point are in its channel's unit (m or rad):
  // the channel analysed is the scenario's own by default, and one of its kind when given.
  const Channel channel = args.channel.empty()
                              ? scenario.channel
                              : scenario_channel_flag(args.channel, "--channel", scenario, false);
  const std::string channel_name(to_string(channel));
  const ChannelEstimators& e = preset.estimators[channel];
  for (const auto& [name, v] : {std::pair{"k1", e.corrector.k1},
                                {"k2", e.corrector.k2},
                                {"k3", e.observer.k3},
                                {"k4", e.observer.k4}}) {
    if (!(v > 0.0)) {
      throw UsageError(args.preset + ": estimators." + name + " of channel " + channel_name +
                       ": expected > 0 for a quasi-linear model, got " + text(v) +
                       " (decotune check lists every rule)");
    }
  }
  const double ts = preset.estimators.sample_period_s;
  const Discretisation scheme = preset.estimators.discretisation;
  const double a_c1 = args.amplitude.value_or(preset.tolerances.corrector_amplitude);
  const double a_o = args.amplitude.value_or(preset.tolerances.observer_amplitude);
  {
    // The models' gains must be numbers at these amplitudes (a tiny amplitude with a tiny eps
    // overflows them).
    const an::SecondOrder c = an::corrector_quasi_linear(e.corrector, a_c1, 1.0);
    const an::SecondOrder o = an::observer_quasi_linear(e.observer, a_o);
    const double a_c2 = c.natural_frequency() * a_c1;
    if (!(std::isfinite(c.a0) && std::isfinite(o.a0) && std::isfinite(o.a1) && a_c2 > 0.0 &&
          std::isfinite(a_c2) &&
          std::isfinite(an::corrector_quasi_linear(e.corrector, a_c1, a_c2).a1))) {
      throw UsageError(
          "--amplitude: expected an amplitude at which the quasi-linear gains of "
          "channel " +
          channel_name + " are finite numbers, got " + text(a_c1) +
          (a_c1 == a_o ? "" : " / " + text(a_o)));
    }
  }
  const an::ChannelAnalysis a = an::analyze_channel(e, channel, scheme, ts, preset.tolerances,
                                                    an::rule_context(scenario), a_c1, a_o);
  std::optional<an::Verification> verification;
  if (args.verify) {
    verification = an::verify_channel(e, channel, scheme, ts, preset.tolerances, scenario);
  }
  const std::vector<an::Rule>& rule_list = verification ? verification->rules : a.rules;
  const an::CorrectorPassThrough& pass = a.corrector_pass_through;
  const an::CorrectorOperatingPoint& op = pass.operating_point;

  if (!args.json) {
    out << "decotune analyze: preset '" << preset.name << "', channel " << channel_name
        << ", scenario '" << scenario.name << "'\n"
        << "  corrector (eq. 13) at A_c1 = " << a.corrector_amplitude
        << " (A_c2 = " << fmt("%.6g", a.corrector_velocity_amplitude) << ", balanced at w_c):\n"
        << "    omega_n = " << fmt("%.6g", a.corrector.natural_frequency())
        << " rad/s, zeta = " << fmt("%.6g", a.corrector.damping())
        << ", y1 -> xh1 bandwidth (-3 dB) = " << fmt("%.6g", a.corrector_bandwidth) << " rad/s\n"
        << "    on the scenario: " << an::to_string(op.regime) << " (velocity error "
        << fmt("%.3g", op.balance.a_c2) << " m/s against radar steps of "
        << fmt("%.3g", op.velocity_step_std) << " m/s RMS), GPS pull " << fmt("%.3g", op.pull_gain)
        << " 1/s\n"
        << "    noise passed over the metric window: GPS n1 -> xh1 "
        << (pass.position_noise.value ? fmt("%.3g", *pass.position_noise.value) : "-")
        << " m, radar n2 -> xh1 "
        << (pass.velocity_noise.value ? fmt("%.3g", *pass.velocity_noise.value) : "-")
        << " m; observer n2 -> xh4 "
        << (a.observer_pass_through.value ? fmt("%.3g", *a.observer_pass_through.value) : "-")
        << " m/s^2\n"
        << "  observer (eq. 14) at A_o = " << a.observer_amplitude << ":\n"
        << "    omega_n = " << fmt("%.6g", a.observer.natural_frequency())
        << " rad/s, zeta = " << fmt("%.6g", a.observer.damping())
        << ", sigma -> xh4 bandwidth (-3 dB) = " << fmt("%.6g", a.observer_bandwidth) << " rad/s\n"
        << "  discrete time, Ts = " << ts << " s, " << to_string(scheme)
        << ": corrector velocity chatter " << fmt("%.4g", a.chatter.simulated)
        << " m/s (2 max|xh2 - y2|)"
        << (a.chatter.orbit_band
                ? " (orbit prediction " + fmt("%.4g", *a.chatter.orbit_band) + ", " +
                      (a.chatter.orbit_false_equilibrium
                           ? std::string("false equilibrium")
                           : "period " + std::to_string(a.chatter.orbit_period)) +
                      ")"
                : std::string(" (no attracting orbit)"))
        << "\n";
    if (verification) {
      out << "\n  quantity                                   predicted     measured      agree\n";
      for (const an::VerifiedQuantity& q : verification->quantities) {
        char line[200];
        decotune::c_snprintf(line, sizeof line, "  %-40s %-13s %-13s %s %s\n", q.id.c_str(),
                             q.predicted ? fmt("%.4g", *q.predicted).c_str() : "-",
                             q.measured ? fmt("%.4g", *q.measured).c_str() : "-",
                             !q.agrees   ? "-  "
                             : *q.agrees ? "yes"
                                         : "NO ",
                             q.unit.c_str());
        out << line;
      }
      for (const an::Rule& r : verification->rules) {
        if (r.source == "measured") {
          out << "  rule " << r.id << " uses the measured value " << fmt("%.4g", r.value) << ": "
              << (r.passed ? "pass" : "FAIL") << "\n";
        }
      }
      out << "\n";
    } else {
      out << "\n";
    }
    out << "  amplitude    corrector omega_n  zeta        observer omega_n  zeta\n";
    for (double amplitude : {1e-3, 1e-2, 1e-1, 1.0, 10.0}) {
      const an::SecondOrder ca = an::corrector_at_amplitude(e.corrector, amplitude);
      const an::SecondOrder oa = an::observer_quasi_linear(e.observer, amplitude);
      char line[160];
      decotune::c_snprintf(line, sizeof line, "  %-10g   %-17.6g  %-10.4g  %-16.6g  %-10.4g\n",
                           amplitude, ca.natural_frequency(), ca.damping(), oa.natural_frequency(),
                           oa.damping());
      out << line;
    }
    return kExitOk;
  }

  auto optional_json = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? json(*v) : json(nullptr);
  };
  auto prediction_json = [&](const an::Prediction& p) {
    return json{{"value", optional_json(p.value)}, {"model", p.model}};
  };
  json rules = json::array();
  for (const an::Rule& r : rule_list) rules.push_back(rule_json(r));
  json doc = {
      {"preset", preset.name},
      {"channel", channel_name},
      {"scenario", scenario.name},
      {"corrector",
       {{"amplitude", a.corrector_amplitude},
        {"velocity_amplitude", a.corrector_velocity_amplitude},
        {"a0", a.corrector.a0},
        {"a1", a.corrector.a1},
        {"omega_n", a.corrector.natural_frequency()},
        {"zeta", a.corrector.damping()},
        {"bandwidth_rad_s", a.corrector_bandwidth},
        {"operating_point",
         {{"regime", an::to_string(op.regime)},
          {"position_error_std", op.position_error_std},
          {"velocity_step_std", op.velocity_step_std},
          {"position_amplitude", op.balance.a_c1},
          {"velocity_amplitude", op.balance.a_c2},
          {"a0", op.balance.model.a0},
          {"a1", op.balance.model.a1},
          {"bandwidth_rad_s", an::low_pass_bandwidth(op.balance.model)},
          {"dither_share", op.dither_share},
          {"pull_gain", op.pull_gain}}},
        {"position_noise_rms", prediction_json(pass.position_noise)},
        {"velocity_noise_rms", prediction_json(pass.velocity_noise)}}},
      {"observer",
       {{"amplitude", a.observer_amplitude},
        {"b0", a.observer.a0},
        {"b1", a.observer.a1},
        {"omega_n", a.observer.natural_frequency()},
        {"zeta", a.observer.damping()},
        {"bandwidth_rad_s", a.observer_bandwidth},
        {"velocity_noise_rms", prediction_json(a.observer_pass_through)}}},
      {"discrete",
       {{"sample_period_s", ts},
        {"discretisation", to_string(scheme)},
        {"corrector_chatter_band", a.chatter.simulated},
        {"corrector_chatter_band_predicted",
         a.chatter.predicted ? json(*a.chatter.predicted) : json(nullptr)},
        {"corrector_chatter_band_quasi_linear", a.chatter.quasi_linear},
        {"observer_chatter_band", a.observer_chatter_band},
        {"observer_chatter_band_quasi_linear", 2.0 * a.observer_boundary},
        {"observer_step_spectral_radius", a.observer_spectral_radius},
        {"corrector_step_spectral_radius", a.corrector_spectral_radius},
        {"corrector_orbits",
         [&] {
           json orbits = json::array();
           for (const an::DiscreteOrbit& o : a.corrector_orbits) {
             orbits.push_back({{"period", o.period},
                               {"attracting", o.attracting},
                               {"false_equilibrium", o.false_equilibrium},
                               {"max_amplitude", o.max_amplitude},
                               {"tau", o.tau}});
           }
           return orbits;
         }()}}},
      {"bode",
       {{"frequency_rad_s", a.frequency_rad_s},
        {"y1_to_xh1", bode_json(a.y1_to_xh1)},
        {"y2_to_xh1", bode_json(a.y2_to_xh1)},
        {"sigma_to_xh4", bode_json(a.sigma_to_xh4)},
        {"n2_to_xh4", bode_json(a.n2_to_xh4)}}},
      {"maps",
       {{"amplitude", a.map_amplitude},
        {"alpha", a.map_alpha},
        {"corrector_omega_n", a.corrector_omega_n.values},
        {"corrector_zeta", a.corrector_zeta.values},
        {"observer_omega_n", a.observer_omega_n.values},
        {"observer_zeta", a.observer_zeta.values}}},
      {"rules", rules},
  };
  if (verification) {
    json quantities = json::array();
    for (const an::VerifiedQuantity& q : verification->quantities) {
      quantities.push_back({{"id", q.id},
                            {"unit", q.unit},
                            {"predicted", optional_json(q.predicted)},
                            {"measured", optional_json(q.measured)},
                            {"tolerance", q.tolerance},
                            {"agrees", q.agrees ? json(*q.agrees) : json(nullptr)},
                            {"model", q.model},
                            {"measurement", q.measurement}});
    }
    doc["verification"] = {{"scenario", scenario.name},
                           {"seeds", an::VerifyOptions{}.seeds},
                           {"quantities", quantities}};
  }
  out << doc.dump(2) << '\n';
  return kExitOk;
}

int run_check(const CheckArgs& args, std::ostream& out) {
  const presets::Preset preset = presets::load_preset(args.preset);
  const DoubleIntegratorScenario scenario = rules_scenario(preset, args.scenario);
  const an::TargetTiming* target = nullptr;
  if (args.fast_pow && args.target.empty()) {
    throw UsageError(
        "--fast-pow: expected --target with it (the flight computer whose "
        "deco_fast_powf cost to use)");
  }
  if (!args.target.empty()) {
    target = an::find_target(args.target, args.fast_pow);
    if (target == nullptr) {
      throw UsageError("--target: expected one of " + an::target_ids() + ", got '" + args.target +
                       "'");
    }
  }
  const an::CheckReport report =
      an::check(preset.estimators, preset.tolerances, an::rule_context(scenario), target);
  const double ts = preset.estimators.sample_period_s;
  constexpr Discretisation kSchemes[] = {Discretisation::kForwardEuler, Discretisation::kRk4,
                                         Discretisation::kSemiImplicit};
  const bool passed = args.strict ? report.passed_strict() : report.passed();

  if (args.json) {
    json rules = json::array();
    for (const an::Rule& r : report.rules) rules.push_back(rule_json(r));
    json exponents = json::array();
    for (const an::ExistenceExponents& x : report.exponents) {
      exponents.push_back(
          {{"channel", to_string(x.channel)},
           {"gamma_c_lower_bound",
            std::isfinite(x.gamma_c_lower_bound) ? json(x.gamma_c_lower_bound) : json(nullptr)},
           {"gamma_o_lower_bound", x.gamma_o_lower_bound},
           {"equation", "Theorem 4.1: gamma_c > (6 - 3 alpha_c)/alpha_c, gamma_o > 1"}});
    }
    json doc{{"preset", preset.name},
             {"scenario", scenario.name},
             {"strict", args.strict},
             {"passed", passed},
             {"rules", rules},
             {"existence_exponents", exponents},
             {"scenario_rules_left_out", left_out_json(report.left_out)}};
    if (target != nullptr) {
      json schemes = json::array();
      for (Discretisation d : kSchemes) {
        const double worst = an::six_channel_step_s(*target, d);
        schemes.push_back({{"scheme", to_string(d)},
                           {"worst_s", worst},
                           {"corrector_worst", an::corrector_step_worst(*target, d)},
                           {"observer_worst", an::observer_step_worst(*target, d)},
                           {"fits_ts", worst <= ts},
                           {"fits_budget", worst <= an::kStepBudgetShare * ts},
                           {"shortest_ts_s", worst / an::kStepBudgetShare}});
      }
      doc["target"] = {{"id", target->id},
                       {"name", target->name},
                       {"unit", target->unit},
                       {"measured", target->measured_how},
                       {"assumption", target->assumption},
                       {"fast_pow", args.fast_pow},
                       {"budget_share", an::kStepBudgetShare},
                       {"sample_period_s", ts},
                       {"schemes", schemes}};
    }
    out << doc.dump(2) << '\n';
  } else {
    // Channels with the same parameters, of the same kind as to the scenario's rules, give the
    // same verdicts: print them once.
    const an::RuleContext context = an::rule_context(scenario);
    std::vector<std::vector<Channel>> groups;
    for (Channel ch : kAllChannels) {
      bool placed = false;
      for (auto& g : groups) {
        if (preset.estimators[g.front()] == preset.estimators[ch] &&
            an::scenario_rules_apply(g.front(), context) == an::scenario_rules_apply(ch, context)) {
          g.push_back(ch);
          placed = true;
          break;
        }
      }
      if (!placed) groups.push_back({ch});
    }
    out << "decotune check: preset '" << preset.name << "', scenario '" << scenario.name << "'"
        << (args.strict ? ", strict" : "") << "\n";
    for (const auto& g : groups) {
      out << "  channel";
      for (Channel ch : g) out << ' ' << to_string(ch);
      out << ":\n";
      for (const an::Rule& r : report.rules) {
        if (r.channel != g.front()) continue;
        char line[160];
        decotune::c_snprintf(line, sizeof line, "    %-4s %-7s %-34s %12.6g %-2s %-12.6g ",
                             r.passed ? "pass" : "FAIL",
                             std::string(an::to_string(r.severity)).c_str(), r.id.c_str(), r.value,
                             r.relation.c_str(), r.threshold);
        out << line << r.equation << "\n";  // the equation whole, however long
        if (!r.passed) out << "         to pass: " << r.hint << "\n";
      }
    }
    out << left_out_line(report.left_out, scenario);
    const an::ExistenceExponents& x = report.exponents.front();
    out << "  informational (Theorem 4.1, channel " << to_string(x.channel)
        << "): errors O(eps_c^(rho gamma_c - 1)) for some gamma_c > "
        << fmt("%.6g", x.gamma_c_lower_bound) << ", O(eps_o^(2 gamma_o - 1)) for gamma_o > 1\n";
    if (target != nullptr) {
      out << "  worst case per step of six correctors and six observers on the " << target->name
          << " (the proved bound times the " << target->measured_how;
      if (*target->assumption != '\0') out << "; " << target->assumption;
      out << "), against Ts = " << fmt("%.6g", ts) << " s and "
          << fmt("%.0f", 100.0 * an::kStepBudgetShare) << " % of it:\n";
      for (Discretisation d : kSchemes) {
        const double worst = an::six_channel_step_s(*target, d);
        char line[200];
        decotune::c_snprintf(
            line, sizeof line,
            "    %-14s %10.4g s  %6.1f %% of Ts  %-13s %-16s shortest Ts %.4g s%s\n",
            std::string(to_string(d)).c_str(), worst, 100.0 * worst / ts,
            worst <= ts ? "fits Ts" : "exceeds Ts",
            worst <= an::kStepBudgetShare * ts ? "fits the budget" : "exceeds the budget",
            worst / an::kStepBudgetShare,
            d == preset.estimators.discretisation ? "  (the set's)" : "");
        out << line;
      }
    }
    int failed_errors = 0, failed_warnings = 0;
    for (const an::Rule& r : report.rules) {
      if (!r.passed) ++(r.severity == an::Severity::kError ? failed_errors : failed_warnings);
    }
    out << "  " << (passed ? "PASSED" : "FAILED") << ": " << failed_errors << " error(s), "
        << failed_warnings << " warning(s) failed over " << report.rules.size() << " rules\n";
  }
  return passed ? kExitOk : kExitNegative;
}

}  // namespace decotune::cli
