#include "document.hpp"

#include <QFileInfo>
#include <QUndoCommand>
#include <exception>
#include <utility>
#include <variant>

namespace decotune::gui {
namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }
std::string s(const QString& q) { return q.toStdString(); }

/// The parameters an undo step restores: the estimators and the control gains.
struct Parameters {
  EstimatorSet estimators;
  ControlGains control;
};

Parameters parameters_of(const presets::Preset& p) { return {p.estimators, p.control}; }

/// One edit of the parameters. Commands of one slider drag (the same non-zero drag id on the
/// same field) merge, so undo takes the whole drag back at once.
class ParameterCommand : public QUndoCommand {
 public:
  ParameterCommand(Document* document, Parameters before, Parameters after, const QString& text,
                   int merge_key, int drag_id)
      : QUndoCommand(text),
        document_(document),
        before_(std::move(before)),
        after_(std::move(after)),
        merge_key_(merge_key),
        drag_id_(drag_id) {}

  void undo() override { apply(before_); }
  void redo() override { apply(after_); }
  int id() const override { return drag_id_ != 0 ? 1 : -1; }
  bool mergeWith(const QUndoCommand* other) override {
    const auto* o = dynamic_cast<const ParameterCommand*>(other);
    if (o == nullptr || o->drag_id_ != drag_id_ || o->merge_key_ != merge_key_) return false;
    after_ = o->after_;
    return true;
  }

 private:
  void apply(const Parameters& p) {
    presets::Preset preset = document_->preset();
    preset.estimators = p.estimators;
    preset.control = p.control;
    document_->restore(preset);
  }

  Document* document_;
  Parameters before_, after_;
  int merge_key_;
  int drag_id_;
};

}  // namespace

Document::Document(QObject* parent) : QObject(parent) {
  connect(&undo_, &QUndoStack::cleanChanged, this, &Document::source_changed);
}

void Document::set_preset(presets::Preset preset, QString source) {
  preset_ = std::move(preset);
  source_ = std::move(source);
  undo_.clear();
  undo_.setClean();
  corrector_amplitude_ = preset_.tolerances.corrector_amplitude;
  observer_amplitude_ = preset_.tolerances.observer_amplitude;
  scenario_choice_.clear();
  if (const auto* di = std::get_if<DoubleIntegratorScenario>(&preset_.scenario)) {
    scenario_ = *di;
    scenario_notice_.clear();
  } else {
    const std::string& own = presets::scenario_name(preset_.scenario);
    scenario_ = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
    scenario_notice_ = QString(
                           "the preset's scenario '%1' is a quadrotor flight; the workbench is "
                           "open loop and simulates gps-large-error instead")
                           .arg(q(own));
  }
  emit preset_replaced();
  emit scenario_changed();
  emit amplitudes_changed();
  emit source_changed();
}

std::optional<QString> Document::load(const QString& name_or_path, presets::Preset* out) {
  try {
    *out = presets::load_preset(s(name_or_path));
    return std::nullopt;
  } catch (const std::exception& e) {
    return q(e.what());
  }
}

std::optional<QString> Document::open(const QString& name_or_path) {
  presets::Preset p;
  if (auto why = load(name_or_path, &p)) return why;
  set_preset(std::move(p), name_or_path);
  return std::nullopt;
}

std::optional<QString> Document::save(const QString& path) {
  try {
    presets::write_file_atomic(s(path), presets::to_yaml(preset_));
  } catch (const std::exception& e) {
    return q(e.what());
  }
  source_ = path;
  undo_.setClean();
  emit source_changed();
  return std::nullopt;
}

bool Document::source_is_file() const {
  // A built-in's name is the built-in even when a file of that name exists (as for the loader).
  for (const std::string& name : presets::builtin_preset_names()) {
    if (source_ == q(name)) return false;
  }
  return QFileInfo(source_).isFile();
}

std::optional<QString> Document::edit(Channel channel, Field field, double value, bool all_channels,
                                      int drag_id) {
  EstimatorSet after = preset_.estimators;
  for (Channel c : kAllChannels) {
    if (c != channel && !all_channels) continue;
    if (auto why = refusal(after, c, field, value)) return q(*why);
    after = with(after, c, field, value);
  }
  if (after == preset_.estimators) return std::nullopt;
  const QString where = all_channels ? QString("all channels") : q(std::string(to_string(channel)));
  const QString text = QString("%1 = %2 (%3)")
                           .arg(q(std::string(info(field).name)))
                           .arg(value, 0, 'g', 6)
                           .arg(where);
  const int merge_key =
      (all_channels ? 100 : static_cast<int>(channel) * 10) + static_cast<int>(field);
  undo_.push(new ParameterCommand(this, parameters_of(preset_), {after, preset_.control}, text,
                                  merge_key, drag_id));
  return std::nullopt;
}

std::optional<QString> Document::set_sample_period(double ts_s) {
  if (auto why = sample_period_refusal(ts_s)) return q(*why);
  if (ts_s == preset_.estimators.sample_period_s) return std::nullopt;
  EstimatorSet after = preset_.estimators;
  after.sample_period_s = ts_s;
  undo_.push(new ParameterCommand(this, parameters_of(preset_), {after, preset_.control},
                                  QString("Ts = %1 s").arg(ts_s, 0, 'g', 6), 1000, 0));
  return std::nullopt;
}

void Document::set_discretisation(Discretisation scheme) {
  if (scheme == preset_.estimators.discretisation) return;
  EstimatorSet after = preset_.estimators;
  after.discretisation = scheme;
  undo_.push(new ParameterCommand(
      this, parameters_of(preset_), {after, preset_.control},
      QString("discretisation %1").arg(q(std::string(to_string(scheme)))), 1001, 0));
}

void Document::apply_parameters(const presets::Preset& tuned, const QString& what) {
  const Parameters after = parameters_of(tuned);
  if (after.estimators == preset_.estimators && after.control == preset_.control) return;
  undo_.push(new ParameterCommand(this, parameters_of(preset_), after, what, 1002, 0));
}

void Document::restore(const presets::Preset& preset) {
  preset_ = preset;
  emit parameters_changed();
}

std::optional<QString> Document::select_scenario(const QString& name_or_path) {
  if (name_or_path.isEmpty()) {
    // The preset's own, as set_preset() resolved it; a quadrotor falls back with its notice.
    if (const auto* di = std::get_if<DoubleIntegratorScenario>(&preset_.scenario)) {
      scenario_ = *di;
    } else {
      scenario_ = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
    }
    scenario_choice_.clear();
    emit scenario_changed();
    return std::nullopt;
  }
  presets::Scenario loaded;
  try {
    loaded = presets::load_scenario(s(name_or_path));
  } catch (const std::exception& e) {
    return q(e.what());
  }
  const auto* di = std::get_if<DoubleIntegratorScenario>(&loaded);
  if (di == nullptr) {
    return QString(
               "%1: the scenario '%2' is a %3 flight in closed loop; the workbench simulates "
               "open-loop double-integrator scenarios only (step, gps-large-error or a file "
               "with plant: double-integrator)")
        .arg(name_or_path, q(presets::scenario_name(loaded)),
             q(std::string(presets::plant_name(loaded))));
  }
  scenario_ = *di;
  scenario_choice_ = name_or_path;
  emit scenario_changed();
  return std::nullopt;
}

void Document::set_amplitudes(double corrector, double observer) {
  if (corrector == corrector_amplitude_ && observer == observer_amplitude_) return;
  corrector_amplitude_ = corrector;
  observer_amplitude_ = observer;
  emit amplitudes_changed();
}

void Document::set_reference(presets::Preset reference, QString tag) {
  reference_ = std::move(reference);
  reference_tag_ = tag.isEmpty() ? QString("reference") : std::move(tag);
  emit reference_changed();
}

std::optional<QString> Document::load_reference(const QString& name_or_path) {
  try {
    presets::Preset p = presets::load_preset(s(name_or_path));
    const QString tag = p.name.empty() ? QFileInfo(name_or_path).completeBaseName() : q(p.name);
    set_reference(std::move(p), tag);
    return std::nullopt;
  } catch (const std::exception& e) {
    return q(e.what());
  }
}

void Document::clear_reference() {
  if (!reference_) return;
  reference_.reset();
  reference_tag_.clear();
  emit reference_changed();
}

QString Document::current_tag() const {
  const QString name = preset_.name.empty() ? QString("current") : q(preset_.name);
  if (reference_ && name == reference_tag_) return "current";
  return name;
}

workbench::Request Document::request() const {
  workbench::Request r;
  r.estimators = preset_.estimators;
  r.tolerances = preset_.tolerances;
  r.scenario = scenario_;
  r.corrector_amplitude = corrector_amplitude_;
  r.observer_amplitude = observer_amplitude_;
  return r;
}

std::optional<workbench::Request> Document::reference_request() const {
  if (!reference_) return std::nullopt;
  workbench::Request r = request();
  r.estimators = reference_->estimators;
  r.tolerances = reference_->tolerances;
  return r;
}

}  // namespace decotune::gui
