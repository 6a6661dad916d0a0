#include "plot_area.hpp"

#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QSignalBlocker>
#include <QSlider>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>
#include <utility>

#include "plot_panel.hpp"

namespace decotune::gui {
namespace {

/// Where a figure goes: page, row, column, column span.
struct Place {
  int page, row, column, span;
};

std::map<std::string, Place, std::less<>> places() {
  return {{"time-response", {0, 0, 0, 2}},
          {"estimate-errors", {0, 1, 0, 1}},
          {"uncertainty", {0, 1, 1, 1}},
          {"bode-magnitude", {1, 0, 0, 1}},
          {"bode-phase", {1, 1, 0, 1}},
          {"natural-frequency", {1, 0, 1, 1}},
          {"damping", {1, 1, 1, 1}},
          {"describing-function-corrector", {2, 0, 0, 1}},
          {"describing-function-observer", {2, 0, 1, 1}},
          {"chatter", {2, 1, 0, 2}}};
}

constexpr double kAmplitudeLogMin = -4.0;
constexpr double kAmplitudeLogMax = 2.0;
constexpr int kAmplitudeSteps = 20;  // per decade

}  // namespace

int PlotArea::amplitude_position(double amplitude) {
  if (!(amplitude > 0.0)) return 0;
  const double p = (std::log10(amplitude) - kAmplitudeLogMin) * kAmplitudeSteps;
  return static_cast<int>(
      std::lround(std::clamp(p, 0.0, (kAmplitudeLogMax - kAmplitudeLogMin) * kAmplitudeSteps)));
}

double PlotArea::amplitude_value(int position) {
  const double v = std::pow(10.0, kAmplitudeLogMin + position / double{kAmplitudeSteps});
  return QString::number(v, 'g', 3).toDouble();
}

PlotArea::PlotArea(QWidget* parent) : QTabWidget(parent) {
  setObjectName("plot_area");
  const QString titles[] = {tr("Time response"), tr("Frequency response"),
                            tr("Describing function and chatter"), tr("Other figures")};
  std::vector<QGridLayout*> grids;
  for (int page = 0; page < 4; ++page) {
    auto* widget = new QWidget;
    auto* outer = new QVBoxLayout(widget);
    outer->setContentsMargins(2, 2, 2, 2);
    if (page == 1) outer->addWidget(amplitude_controls());
    auto* grid = new QGridLayout;
    grid->setSpacing(2);
    outer->addLayout(grid, 1);
    grids.push_back(grid);
    addTab(widget, titles[page]);
  }
  const auto where = places();
  int others = 0;
  for (const std::string& id : workbench::figure_ids()) {
    auto* panel = new PlotPanel(id);
    panels_.push_back(panel);
    by_id_[id] = panel;
    const auto it = where.find(id);
    const Place p = it != where.end() ? it->second : Place{3, others / 2, others % 2, 1};
    if (it == where.end()) ++others;
    grids[static_cast<std::size_t>(p.page)]->addWidget(panel, p.row, p.column, 1, p.span);
  }
  if (others == 0) removeTab(3);
}

QWidget* PlotArea::amplitude_controls() {
  auto* box = new QWidget;
  auto* row = new QHBoxLayout(box);
  row->setContentsMargins(4, 0, 4, 0);
  auto make = [&](const QString& name, QSlider*& slider, QLabel*& label) {
    slider = new QSlider(Qt::Horizontal);
    slider->setObjectName(name);
    slider->setRange(0, static_cast<int>((kAmplitudeLogMax - kAmplitudeLogMin) * kAmplitudeSteps));
    slider->setPageStep(kAmplitudeSteps / 2);
    slider->setToolTip(tr("logarithmic, 1e-4 to 100"));
    label = new QLabel;
    label->setMinimumWidth(150);
    row->addWidget(label);
    row->addWidget(slider, 1);
  };
  make("corrector_amplitude", corrector_slider_, corrector_label_);
  row->addSpacing(16);
  make("observer_amplitude", observer_slider_, observer_label_);
  connect(corrector_slider_, &QSlider::valueChanged, this,
          [this](int position) { amplitude_moved(true, position); });
  connect(observer_slider_, &QSlider::valueChanged, this,
          [this](int position) { amplitude_moved(false, position); });
  set_amplitudes(1.0, 0.1, Channel::kX);
  return box;
}

void PlotArea::set_amplitudes(double corrector, double observer, Channel channel) {
  channel_ = channel;
  corrector_amplitude_ = corrector;
  observer_amplitude_ = observer;
  {
    const QSignalBlocker a(corrector_slider_), b(observer_slider_);
    corrector_slider_->setValue(amplitude_position(corrector));
    observer_slider_->setValue(amplitude_position(observer));
  }
  const QString unit = QString::fromUtf8(position_unit(channel).data());
  corrector_label_->setText(tr("Corrector A_c1 = %1 %2").arg(corrector, 0, 'g', 3).arg(unit));
  observer_label_->setText(tr("Observer A_o = %1 %2/s").arg(observer, 0, 'g', 3).arg(unit));
}

void PlotArea::amplitude_moved(bool corrector, int position) {
  // Only the moved slider's amplitude changes; the other stays as it was set, which need not be
  // one of its slider's steps.
  const double c = corrector ? amplitude_value(position) : corrector_amplitude_;
  const double o = corrector ? observer_amplitude_ : amplitude_value(position);
  set_amplitudes(c, o, channel_);
  emit amplitudes_requested(c, o);
}

void PlotArea::set_tags(QString current, QString reference) {
  current_tag_ = std::move(current);
  reference_tag_ = std::move(reference);
}

PlotPanel* PlotArea::panel(const std::string& figure_id) const {
  const auto it = by_id_.find(figure_id);
  return it == by_id_.end() ? nullptr : it->second;
}

void PlotArea::draw(PlotPanel* panel, const workbench::LiveResult& live,
                    const workbench::ExtendedResult* extended,
                    const workbench::LiveResult* reference_live,
                    const workbench::ExtendedResult* reference_extended) {
  workbench::Figure figure = workbench::make_figure(panel->figure_id(), live, extended);
  if (reference_live != nullptr) {
    figure = workbench::overlay(
        std::move(figure),
        workbench::make_figure(panel->figure_id(), *reference_live, reference_extended),
        current_tag_.toStdString(), reference_tag_.toStdString());
  }
  panel->show_figure(figure);
}

void PlotArea::show_live(const LiveUpdate& update) {
  last_live_ = update;
  for (PlotPanel* panel : panels_) {
    if (workbench::needs_extended(panel->figure_id())) continue;
    draw(panel, *update.live, nullptr, update.reference.get(), nullptr);
  }
}

void PlotArea::show_not_computed(const QString& why, bool extended_only) {
  if (!extended_only) last_live_ = LiveUpdate{};
  for (PlotPanel* panel : panels_) {
    if (extended_only && !workbench::needs_extended(panel->figure_id())) continue;
    panel->show_not_computed(why.toStdString());
  }
}

void PlotArea::show_extended(const ExtendedUpdate& update) {
  if (!last_live_.live || last_live_.generation != update.generation) return;
  for (PlotPanel* panel : panels_) {
    if (!workbench::needs_extended(panel->figure_id())) continue;
    draw(panel, *last_live_.live, update.extended.get(), last_live_.reference.get(),
         update.reference.get());
  }
}

}  // namespace decotune::gui
