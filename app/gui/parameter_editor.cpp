#include "parameter_editor.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

#include "number_box.hpp"

namespace decotune::gui {
namespace {

QString q(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

constexpr double kLogMin = -3.0;  // decades of the gains' sliders
constexpr double kLogMax = 4.0;
constexpr int kLogSteps = 100;  // per decade
constexpr int kLinearSteps = 1000;

QString field_tooltip(const FieldInfo& f) {
  return QString("%1 (%2) of the %3, %4")
      .arg(q(f.name), q(f.meaning), f.corrector ? "signal corrector" : "uncertainty observer",
           f.corrector ? "eq. (13)" : "eq. (14)");
}

}  // namespace

int ParameterEditor::slider_position(Field field, double value) {
  if (info(field).gain) {
    if (!(value > 0.0)) return 0;
    const double p = (std::log10(value) - kLogMin) * kLogSteps;
    return static_cast<int>(std::lround(std::clamp(p, 0.0, (kLogMax - kLogMin) * kLogSteps)));
  }
  const double p = value * kLinearSteps;
  return static_cast<int>(std::lround(std::clamp(p, 1.0, kLinearSteps - 1.0)));
}

double ParameterEditor::slider_value(Field field, int position) {
  if (info(field).gain) {
    // Four significant digits: a slider step is 2.3 % of the value.
    const double v = std::pow(10.0, kLogMin + position / static_cast<double>(kLogSteps));
    return QString::number(v, 'g', 4).toDouble();
  }
  return position / static_cast<double>(kLinearSteps);
}

ParameterEditor::ParameterEditor(QWidget* parent) : QWidget(parent) {
  channel_box_ = new QComboBox;
  channel_box_->setObjectName("channel_box");
  for (Channel c : kAllChannels) channel_box_->addItem(q(to_string(c)), static_cast<int>(c));
  all_channels_box_ = new QCheckBox(tr("Edit all six channels together"));
  all_channels_box_->setObjectName("all_channels_box");
  all_channels_box_->setToolTip(
      tr("An edit sets the value on x, y, z, psi, theta and phi at once (the paper uses one set "
         "for all channels)"));

  auto* channel_row = new QFormLayout;
  channel_row->addRow(tr("Channel"), channel_box_);

  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addLayout(channel_row);
  layout->addWidget(all_channels_box_);

  auto make_group = [&](bool corrector) {
    auto* group = new QGroupBox(corrector ? tr("Signal corrector, eq. (13)")
                                          : tr("Uncertainty observer, eq. (14)"));
    auto* grid = new QGridLayout(group);
    grid->setVerticalSpacing(1);
    grid->setColumnStretch(2, 1);
    int line = 0;
    if (corrector) {
      auto* rho = new QLabel(tr("ρ = α_c/(2-α_c); position in m (x, y, z) or rad (ψ, θ, φ)"));
      rho->setStyleSheet("color: #555");
      grid->addWidget(rho, line++, 0, 1, 4);
    }
    for (const FieldInfo& f : all_fields()) {
      if (f.corrector != corrector) continue;
      Row& row = rows_[static_cast<std::size_t>(f.field)];
      auto* label = new QLabel(q(f.symbol));
      label->setToolTip(field_tooltip(f));
      auto* spin = new NumberBox;
      spin->setObjectName(q(f.name));
      spin->setToolTip(field_tooltip(f));
      // The engine decides what is acceptable: the box holds any double, clamps and rounds
      // nothing.
      spin->setMinimumWidth(80);
      row.spin = spin;
      row.slider = new QSlider(Qt::Horizontal);
      row.slider->setObjectName(q(f.name) + "_slider");
      row.slider->setRange(f.gain ? 0 : 1, f.gain
                                               ? static_cast<int>((kLogMax - kLogMin) * kLogSteps)
                                               : kLinearSteps - 1);
      row.slider->setPageStep(f.gain ? kLogSteps / 4 : kLinearSteps / 20);
      row.slider->setToolTip(f.gain ? tr("logarithmic, 0.001 to 10000") : tr("linear, 0 to 1"));
      row.unit = new QLabel;
      row.unit->setStyleSheet("color: #555");
      row.refusal = new QLabel;
      row.refusal->setObjectName(q(f.name) + "_refusal");
      row.refusal->setStyleSheet("color: #b00020");
      row.refusal->setWordWrap(true);
      row.refusal->setVisible(false);
      row.slider->setMinimumWidth(90);
      grid->addWidget(label, line, 0);
      grid->addWidget(spin, line, 1);
      grid->addWidget(row.slider, line, 2);
      grid->addWidget(row.unit, line, 3);
      grid->addWidget(row.refusal, line + 1, 0, 1, 4);
      line += 2;

      const Field field = f.field;
      connect(spin, &NumberBox::valueChanged, this,
              [this, field](double v) { spin_edited(field, v); });
      connect(spin, &NumberBox::text_refused, this,
              [this, field](const QString& text, const QString& why) {
                show_refusal(field, text, why);
              });
      connect(row.slider, &QSlider::valueChanged, this,
              [this, field](int p) { slider_moved(field, p); });
      connect(row.slider, &QSlider::sliderPressed, this, [this] { drag_id_ = ++drag_counter_; });
      connect(row.slider, &QSlider::sliderReleased, this, [this] { drag_id_ = 0; });
    }
    layout->addWidget(group);
  };
  make_group(true);
  make_group(false);

  auto* discrete = new QGroupBox(tr("Discrete time (flight code)"));
  auto* form = new QFormLayout(discrete);
  ts_box_ = new NumberBox;
  ts_box_->setObjectName("sample_period_s");
  ts_box_->setToolTip(tr("Ts, the period at which the flight code runs the estimators (s)"));
  ts_refusal_ = new QLabel;
  ts_refusal_->setStyleSheet("color: #b00020");
  ts_refusal_->setVisible(false);
  scheme_box_ = new QComboBox;
  scheme_box_->setObjectName("discretisation");
  for (Discretisation d :
       {Discretisation::kForwardEuler, Discretisation::kRk4, Discretisation::kSemiImplicit}) {
    scheme_box_->addItem(q(to_string(d)), static_cast<int>(d));
  }
  form->addRow(tr("Ts (s)"), ts_box_);
  form->addRow(ts_refusal_);
  form->addRow(tr("Discretisation"), scheme_box_);
  layout->addWidget(discrete);
  layout->addStretch(1);

  connect(channel_box_, &QComboBox::currentIndexChanged, this, [this] { show_values(); });
  connect(ts_box_, &NumberBox::text_refused, this, [this](const QString& text, const QString& why) {
    ts_refusal_->setText(tr("Ts = %1 refused: %2").arg(text, why));
    ts_refusal_->setVisible(true);
  });
  connect(ts_box_, &NumberBox::valueChanged, this, [this](double v) {
    if (auto why = sample_period_refusal(v)) {
      ts_refusal_->setText(q(*why));
      ts_refusal_->setVisible(true);
      const QSignalBlocker block(ts_box_);
      ts_box_->setValue(set_.sample_period_s);
      return;
    }
    ts_refusal_->setVisible(false);
    emit sample_period_requested(v);
  });
  connect(scheme_box_, &QComboBox::currentIndexChanged, this, [this] {
    emit discretisation_requested(static_cast<Discretisation>(scheme_box_->currentData().toInt()));
  });
  show_values();
}

void ParameterEditor::set_estimators(const EstimatorSet& set) {
  set_ = set;
  show_values();
}

void ParameterEditor::set_channel(Channel channel) {
  channel_box_->setCurrentIndex(channel_box_->findData(static_cast<int>(channel)));
}

Channel ParameterEditor::channel() const {
  return static_cast<Channel>(channel_box_->currentData().toInt());
}

void ParameterEditor::set_simulated_channel(Channel channel) {
  for (Channel c : kAllChannels) {
    const int i = channel_box_->findData(static_cast<int>(c));
    channel_box_->setItemText(
        i, c == channel ? q(to_string(c)) + tr(" (simulated)") : q(to_string(c)));
  }
}

bool ParameterEditor::all_channels() const { return all_channels_box_->isChecked(); }

NumberBox* ParameterEditor::spin_box(Field field) const {
  return rows_[static_cast<std::size_t>(field)].spin;
}
QSlider* ParameterEditor::slider(Field field) const {
  return rows_[static_cast<std::size_t>(field)].slider;
}
QLabel* ParameterEditor::refusal_label(Field field) const {
  return rows_[static_cast<std::size_t>(field)].refusal;
}

void ParameterEditor::show_values() {
  const Channel c = channel();
  for (const FieldInfo& f : all_fields()) {
    Row& row = rows_[static_cast<std::size_t>(f.field)];
    const double v = get(set_, c, f.field);
    {
      const QSignalBlocker block(row.spin);
      row.spin->setValue(v);
    }
    // A slider being dragged keeps its own position (it may sit between two values).
    if (!row.slider->isSliderDown()) {
      const QSignalBlocker block(row.slider);
      row.slider->setValue(slider_position(f.field, v));
    }
    row.unit->setText(q(unit(f.field, c)));
  }
  {
    const QSignalBlocker block(ts_box_);
    ts_box_->setValue(set_.sample_period_s);
  }
  const QSignalBlocker block(scheme_box_);
  scheme_box_->setCurrentIndex(scheme_box_->findData(static_cast<int>(set_.discretisation)));
}

void ParameterEditor::spin_edited(Field field, double value) { offer(field, value, 0); }

void ParameterEditor::slider_moved(Field field, int position) {
  const Row& row = rows_[static_cast<std::size_t>(field)];
  const double value = slider_value(field, position);
  if (offer(field, value, row.slider->isSliderDown() ? drag_id_ : 0)) {
    const QSignalBlocker block(row.spin);
    row.spin->setValue(value);
  }
}

bool ParameterEditor::offer(Field field, double value, int drag_id) {
  Row& row = rows_[static_cast<std::size_t>(field)];
  const Channel c = channel();
  std::optional<std::string> why;
  for (Channel other : kAllChannels) {
    if (other != c && !all_channels()) continue;
    if (!why) why = refusal(set_, other, field, value);
  }
  if (why) {
    show_refusal(field, NumberBox::text_of(value), q(*why));
    return false;
  }
  row.refusal->clear();
  row.refusal->setVisible(false);
  emit edit_requested(c, field, value, all_channels(), drag_id);
  return true;
}

void ParameterEditor::show_refusal(Field field, const QString& text, const QString& why) {
  Row& row = rows_[static_cast<std::size_t>(field)];
  row.refusal->setText(tr("%1 = %2 refused: %3").arg(q(info(field).name), text, why));
  row.refusal->setVisible(true);
  show_values();
}

}  // namespace decotune::gui
