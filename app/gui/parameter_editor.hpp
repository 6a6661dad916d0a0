#pragma once
// The parameter editor: for the chosen channel (x, y, z, psi, theta, phi) the corrector's k1,
// k2, alpha_c, eps_c (eq. 13) and the observer's k3, k4, alpha_o, eps_o (eq. 14), each with a
// number box (NumberBox: any double, never clamped or rounded), a slider (logarithmic for the
// gains) and its unit, plus the sample period Ts and the discretisation. A value the engine
// refuses (CorrectorParams/ObserverParams::is_valid), or text that is not a finite double, is
// not passed on: the row shows the reason and the last accepted value comes back.
//
// The editor holds no parameters of its own: it shows what set_estimators() gives it and asks
// for changes through its signals (the document applies them as undoable edits).
#include <QWidget>
#include <array>

#include "decotune/engine/parameters.hpp"
#include "parameter_fields.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;

namespace decotune::gui {

class NumberBox;

class ParameterEditor : public QWidget {
  Q_OBJECT

 public:
  explicit ParameterEditor(QWidget* parent = nullptr);

  /// Shows `set` (without emitting any request).
  void set_estimators(const EstimatorSet& set);
  /// The channel whose parameters are shown.
  void set_channel(Channel channel);
  Channel channel() const;
  /// Marks the channel the scenario simulates in the channel selector.
  void set_simulated_channel(Channel channel);
  /// Whether an edit applies to every channel at once.
  bool all_channels() const;

  NumberBox* spin_box(Field field) const;
  QSlider* slider(Field field) const;
  /// The row's refusal message (empty while the last value was accepted).
  QLabel* refusal_label(Field field) const;
  NumberBox* sample_period_box() const noexcept { return ts_box_; }
  QComboBox* discretisation_box() const noexcept { return scheme_box_; }
  QComboBox* channel_box() const noexcept { return channel_box_; }
  QCheckBox* all_channels_box() const noexcept { return all_channels_box_; }

  /// Slider positions: the gains' slider spans 1e-3 .. 1e4 in 0.01 decades, the alphas' and
  /// eps's (0, 1) in steps of 0.001.
  static int slider_position(Field field, double value);
  static double slider_value(Field field, int position);

 signals:
  /// A new accepted value. drag_id is non-zero while a slider is dragged (one id per drag), so
  /// the edits of one drag can merge into one undo step.
  void edit_requested(decotune::Channel channel, decotune::gui::Field field, double value,
                      bool all_channels, int drag_id);
  void sample_period_requested(double ts_s);
  void discretisation_requested(decotune::Discretisation scheme);

 private:
  struct Row {
    NumberBox* spin{nullptr};
    QSlider* slider{nullptr};
    QLabel* unit{nullptr};
    QLabel* refusal{nullptr};
  };

  void show_values();
  void spin_edited(Field field, double value);
  void slider_moved(Field field, int position);
  /// Passes `value` on when the engine accepts it; shows the reason and restores otherwise.
  bool offer(Field field, double value, int drag_id);
  /// Shows why `text` was not taken for `field` and restores the accepted values.
  void show_refusal(Field field, const QString& text, const QString& why);

  std::array<Row, 8> rows_{};
  QComboBox* channel_box_{nullptr};
  QCheckBox* all_channels_box_{nullptr};
  NumberBox* ts_box_{nullptr};
  QLabel* ts_refusal_{nullptr};
  QComboBox* scheme_box_{nullptr};
  EstimatorSet set_;
  int drag_counter_{0};
  int drag_id_{0};
};

}  // namespace decotune::gui
