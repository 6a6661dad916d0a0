// decotune df, analyze and check: describing functions, quasi-linear models and rule checks.
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "decotune/analysis/describing_function.hpp"
#include "decotune/analysis/discrete.hpp"
#include "decotune/analysis/quasi_linear.hpp"
#include "decotune/analysis/rules.hpp"
#include "decotune/presets/presets.hpp"

namespace decotune::cli {

namespace {

using nlohmann::json;
namespace an = decotune::analysis;

std::string fmt(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

json bode_json(const an::Bode& b) {
  return {{"magnitude_db", b.magnitude_db}, {"phase_deg", b.phase_deg}};
}

constexpr int kMapAmplitudes = 200;
constexpr int kMapAlphas = 50;
constexpr int kBodePoints = 500;

}  // namespace

int run_df(const DfArgs& args, std::ostream& out) {
  if (!args.alpha || !(std::isfinite(*args.alpha) && *args.alpha >= 0.0 && *args.alpha <= 1.0)) {
    throw UsageError("--alpha: expected a number in [0, 1]" +
                     (args.alpha ? ", got " + std::to_string(*args.alpha) : std::string()));
  }
  require_positive(args.amplitude, "--amplitude", "a finite number > 0");
  if (!args.amplitude) throw UsageError("--amplitude: expected a finite number > 0");
  const double omega = an::omega(*args.alpha);
  const double gain = an::describing_function_gain(*args.alpha, *args.amplitude);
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

int run_analyze(const AnalyzeArgs& args, std::ostream& out) {
  require_positive(args.amplitude, "--amplitude", "a finite amplitude > 0");
  const Channel channel = parse_channel_flag(args.channel, "--channel");
  const presets::Preset preset = presets::load_preset(args.preset);
  const ChannelEstimators& e = preset.estimators[channel];
  const double a_c1 = args.amplitude.value_or(preset.tolerances.corrector_amplitude);
  const double a_o = args.amplitude.value_or(preset.tolerances.observer_amplitude);
  for (const auto& [name, v] : {std::pair{"k1", e.corrector.k1}, {"k2", e.corrector.k2},
                                {"k3", e.observer.k3}, {"k4", e.observer.k4}}) {
    if (!(v > 0.0)) {
      throw UsageError(std::string("analyze: ") + name + " of channel " + args.channel +
                       " must be > 0 for a quasi-linear model, got " + std::to_string(v) +
                       " (decotune check lists every rule)");
    }
  }

  const an::SecondOrder c = an::corrector_at_amplitude(e.corrector, a_c1);
  const an::SecondOrder o = an::observer_quasi_linear(e.observer, a_o);
  const double ts = preset.estimators.sample_period_s;
  const an::ChatterBand chatter = an::corrector_chatter(e.corrector, preset.estimators.discretisation, ts);

  const double w_lo = 1e-2 * std::min(c.natural_frequency(), o.natural_frequency());
  const double w_hi = 1e2 * std::max(c.natural_frequency(), o.natural_frequency());
  const std::vector<double> w = an::log_grid(w_lo, w_hi, kBodePoints);

  if (!args.json) {
    out << "decotune analyze: preset '" << preset.name << "', channel " << args.channel << "\n"
        << "  corrector (eq. 13) at A_c1 = " << a_c1 << " (A_c2 = w_c A_c1 = "
        << fmt("%.6g", c.natural_frequency() * a_c1) << "):\n"
        << "    omega_n = " << fmt("%.6g", c.natural_frequency()) << " rad/s, zeta = "
        << fmt("%.6g", c.damping()) << ", y1 -> xh1 bandwidth (-3 dB) = "
        << fmt("%.6g", an::low_pass_bandwidth(c)) << " rad/s\n"
        << "  observer (eq. 14) at A_o = " << a_o << ":\n"
        << "    omega_n = " << fmt("%.6g", o.natural_frequency()) << " rad/s, zeta = "
        << fmt("%.6g", o.damping()) << ", sigma -> xh4 bandwidth (-3 dB) = "
        << fmt("%.6g", an::low_pass_bandwidth(o)) << " rad/s\n"
        << "  discrete time, Ts = " << ts << " s, " << to_string(preset.estimators.discretisation)
        << ": corrector velocity chatter " << fmt("%.4g", chatter.simulated) << " m/s peak-to-peak"
        << (chatter.predicted ? " (period-2 prediction " + fmt("%.4g", *chatter.predicted) + ")"
                              : std::string())
        << "\n\n"
        << "  amplitude    corrector omega_n  zeta        observer omega_n  zeta\n";
    for (double a : {1e-3, 1e-2, 1e-1, 1.0, 10.0}) {
      const an::SecondOrder ca = an::corrector_at_amplitude(e.corrector, a);
      const an::SecondOrder oa = an::observer_quasi_linear(e.observer, a);
      char line[160];
      std::snprintf(line, sizeof line, "  %-10g   %-17.6g  %-10.4g  %-16.6g  %-10.4g\n", a,
                    ca.natural_frequency(), ca.damping(), oa.natural_frequency(), oa.damping());
      out << line;
    }
    return kExitOk;
  }

  // Maps over amplitude (log grid) and alpha, other parameters as in the preset.
  const std::vector<double> amplitudes = an::log_grid(1e-4, 1e2, kMapAmplitudes);
  std::vector<double> alphas;
  for (int i = 0; i < kMapAlphas; ++i) alphas.push_back((i + 0.5) / kMapAlphas);
  json c_wn = json::array(), c_zeta = json::array(), o_wn = json::array(), o_zeta = json::array();
  for (double alpha : alphas) {
    CorrectorParams cp = e.corrector;
    cp.alpha_c = alpha;
    ObserverParams op = e.observer;
    op.alpha_o = alpha;
    std::vector<double> r1, r2, r3, r4;
    for (double a : amplitudes) {
      const an::SecondOrder cm = an::corrector_at_amplitude(cp, a);
      const an::SecondOrder om = an::observer_quasi_linear(op, a);
      r1.push_back(cm.natural_frequency());
      r2.push_back(cm.damping());
      r3.push_back(om.natural_frequency());
      r4.push_back(om.damping());
    }
    c_wn.push_back(r1);
    c_zeta.push_back(r2);
    o_wn.push_back(r3);
    o_zeta.push_back(r4);
  }
  json doc = {
      {"preset", preset.name},
      {"channel", args.channel},
      {"corrector",
       {{"amplitude", a_c1},
        {"velocity_amplitude", c.natural_frequency() * a_c1},
        {"a0", c.a0},
        {"a1", c.a1},
        {"omega_n", c.natural_frequency()},
        {"zeta", c.damping()},
        {"bandwidth_rad_s", an::low_pass_bandwidth(c)}}},
      {"observer",
       {{"amplitude", a_o},
        {"b0", o.a0},
        {"b1", o.a1},
        {"omega_n", o.natural_frequency()},
        {"zeta", o.damping()},
        {"bandwidth_rad_s", an::low_pass_bandwidth(o)}}},
      {"discrete",
       {{"sample_period_s", ts},
        {"discretisation", to_string(preset.estimators.discretisation)},
        {"corrector_chatter_band", chatter.simulated},
        {"corrector_chatter_band_predicted",
         chatter.predicted ? json(*chatter.predicted) : json(nullptr)}}},
      {"bode",
       {{"frequency_rad_s", w},
        {"y1_to_xh1", bode_json(an::bode(an::position_to_estimate(c), w))},
        {"y2_to_xh1", bode_json(an::bode(an::velocity_to_estimate(c), w))},
        {"sigma_to_xh4", bode_json(an::bode(an::uncertainty_to_estimate(o), w))},
        {"n2_to_xh4", bode_json(an::bode(an::noise_to_uncertainty_estimate(o), w))}}},
      {"maps",
       {{"amplitude", amplitudes},
        {"alpha", alphas},
        {"corrector_omega_n", c_wn},
        {"corrector_zeta", c_zeta},
        {"observer_omega_n", o_wn},
        {"observer_zeta", o_zeta}}},
  };
  out << doc.dump(2) << '\n';
  return kExitOk;
}

int run_check(const CheckArgs& args, std::ostream& out) {
  const presets::Preset preset = presets::load_preset(args.preset);
  const DoubleIntegratorScenario scenario =
      args.scenario.empty() ? preset.scenario : presets::load_scenario(args.scenario);
  const an::CheckReport report =
      an::check(preset.estimators, preset.tolerances, an::rule_context(scenario));
  const bool passed = args.strict ? report.passed_strict() : report.passed();

  if (args.json) {
    json rules = json::array();
    for (const an::Rule& r : report.rules) {
      rules.push_back({{"id", r.id},
                       {"channel", to_string(r.channel)},
                       {"passed", r.passed},
                       {"value", std::isfinite(r.value) ? json(r.value) : json(nullptr)},
                       {"relation", r.relation},
                       {"threshold", r.threshold},
                       {"equation", r.equation},
                       {"severity", an::to_string(r.severity)},
                       {"hint", r.hint}});
    }
    out << json{{"preset", preset.name},
                {"scenario", scenario.name},
                {"strict", args.strict},
                {"passed", passed},
                {"rules", rules}}
               .dump(2)
        << '\n';
  } else {
    // Channels with the same parameters give the same verdicts: print them once.
    std::vector<std::vector<Channel>> groups;
    for (Channel ch : kAllChannels) {
      bool placed = false;
      for (auto& g : groups) {
        if (preset.estimators[g.front()] == preset.estimators[ch]) {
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
        char line[256];
        std::snprintf(line, sizeof line, "    %-4s %-7s %-34s %12.6g %-2s %-12.6g %s\n",
                      r.passed ? "pass" : "FAIL", std::string(an::to_string(r.severity)).c_str(),
                      r.id.c_str(), r.value, r.relation.c_str(), r.threshold,
                      r.equation.c_str());
        out << line;
        if (!r.passed) out << "         to pass: " << r.hint << "\n";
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
