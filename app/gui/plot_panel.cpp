#include "plot_panel.hpp"

#include <qcustomplot.h>

#include <QVBoxLayout>
#include <utility>

#include "decotune/qt/figure_view.hpp"

namespace decotune::gui {

PlotPanel::PlotPanel(std::string figure_id, QWidget* parent)
    : QWidget(parent), figure_id_(std::move(figure_id)), plot_(new QCustomPlot) {
  setObjectName(QString::fromStdString("plot_" + figure_id_));
  plot_->setObjectName(QString::fromStdString(figure_id_));
  plot_->setInteractions(QCP::iRangeDrag | QCP::iRangeZoom);
  plot_->setMinimumSize(240, 160);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(plot_);
}

void PlotPanel::show_figure(const workbench::Figure& figure) {
  qt::draw_figure(*plot_, figure);
  ++draws_;
}

void PlotPanel::show_not_computed(const std::string& why) {
  workbench::Figure empty;
  empty.id = figure_id_;
  empty.title = figure_id_ + ": not computed (" + why + ")";
  show_figure(empty);
}

}  // namespace decotune::gui
