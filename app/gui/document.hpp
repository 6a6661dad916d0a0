#pragma once
// What the window works on: the preset being edited (with the undo stack of its parameter
// edits), the open-loop scenario it is simulated on, the amplitudes of the quasi-linear plots
// and the optional reference set it is compared with. Plain state and file I/O through the
// presets library; the panels show it and the live controller computes from its requests.
#include <QObject>
#include <QString>
#include <QUndoStack>
#include <optional>
#include <string>

#include "decotune/presets/presets.hpp"
#include "decotune/workbench/workbench.hpp"
#include "parameter_fields.hpp"

namespace decotune::gui {

class Document : public QObject {
  Q_OBJECT

 public:
  explicit Document(QObject* parent = nullptr);

  /// Replaces the preset (clearing the undo history). `source` is the name or path it came
  /// from ("paper" for the built-in), shown in the title and used by Save. The scenario becomes
  /// the preset's own when it is a double integrator, else the built-in gps-large-error (the
  /// workbench is open loop); scenario_notice() says so.
  void set_preset(presets::Preset preset, QString source);
  /// load_preset(name_or_path) into `*out`; on a PresetError the loader's message.
  static std::optional<QString> load(const QString& name_or_path, presets::Preset* out);
  /// load() then set_preset(); on a PresetError nothing changes and the loader's message is
  /// returned.
  std::optional<QString> open(const QString& name_or_path);
  /// Writes to_yaml(preset) atomically to `path`, which becomes the source; the undo stack is
  /// marked clean. Returns the error message when it cannot.
  std::optional<QString> save(const QString& path);

  const presets::Preset& preset() const noexcept { return preset_; }
  const QString& source() const noexcept { return source_; }
  /// Whether the source is a file (Save writes there) rather than a built-in's name.
  bool source_is_file() const;
  QUndoStack& undo_stack() noexcept { return undo_; }

  /// One parameter edit as an undoable command; all_channels sets the value on every channel.
  /// Edits with the same non-zero drag_id of the same field merge into one command (a slider
  /// drag). Returns the engine's reason, and changes nothing, when the value is refused.
  std::optional<QString> edit(Channel channel, Field field, double value, bool all_channels = false,
                              int drag_id = 0);
  std::optional<QString> set_sample_period(double ts_s);
  void set_discretisation(Discretisation scheme);
  /// Replaces the estimators and control gains by `tuned`'s as one undoable command named
  /// `what` (accepting a tuning result, reverting to the original).
  void apply_parameters(const presets::Preset& tuned, const QString& what);

  /// Selects an open-loop scenario: "" (the preset's own), a built-in name or a scenario file.
  /// A quadrotor scenario or a file that does not load is refused with the message.
  std::optional<QString> select_scenario(const QString& name_or_path);
  const DoubleIntegratorScenario& scenario() const noexcept { return scenario_; }
  /// What select_scenario() was given ("" for the preset's own).
  const QString& scenario_choice() const noexcept { return scenario_choice_; }
  /// Why the preset's own scenario is not the one simulated ("" when it is).
  const QString& scenario_notice() const noexcept { return scenario_notice_; }

  /// Amplitudes of the quasi-linear (Bode) plots: A_c1 (m or rad) and A_o (m/s or rad/s).
  /// set_preset() resets them to the preset's design tolerances.
  void set_amplitudes(double corrector, double observer);
  double corrector_amplitude() const noexcept { return corrector_amplitude_; }
  double observer_amplitude() const noexcept { return observer_amplitude_; }

  /// The set compared with the current one on every plot, tagged `tag` in the legends.
  void set_reference(presets::Preset reference, QString tag);
  std::optional<QString> load_reference(const QString& name_or_path);
  void clear_reference();
  const std::optional<presets::Preset>& reference() const noexcept { return reference_; }
  const QString& reference_tag() const noexcept { return reference_tag_; }
  /// The current set's tag in overlays: its name, or "current" when it has none or when it
  /// equals the reference's tag.
  QString current_tag() const;

  /// What the live controller computes for the current set and for the reference.
  workbench::Request request() const;
  std::optional<workbench::Request> reference_request() const;

  /// Used by the undo commands only.
  void restore(const presets::Preset& preset);

 signals:
  /// The estimators (or control gains) changed: an edit, an undo, a redo.
  void parameters_changed();
  /// A new preset replaced the old one.
  void preset_replaced();
  void scenario_changed();
  void amplitudes_changed();
  void reference_changed();
  void source_changed();

 private:
  presets::Preset preset_;
  QString source_;
  QUndoStack undo_;
  DoubleIntegratorScenario scenario_;
  QString scenario_choice_;
  QString scenario_notice_;
  double corrector_amplitude_{1.0};
  double observer_amplitude_{0.1};
  std::optional<presets::Preset> reference_;
  QString reference_tag_;
};

}  // namespace decotune::gui
