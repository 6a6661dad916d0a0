#pragma once
// One plot of the window: a QCustomPlot that shows one workbench figure, drawn by
// decotune::qt::draw_figure (the renderer `decotune plot` uses too, so files and window agree).
#include <QWidget>
#include <string>

#include "decotune/workbench/workbench.hpp"

class QCustomPlot;

namespace decotune::gui {

class PlotPanel : public QWidget {
  Q_OBJECT

 public:
  explicit PlotPanel(std::string figure_id, QWidget* parent = nullptr);

  const std::string& figure_id() const noexcept { return figure_id_; }
  /// Draws `figure` (whose id is figure_id()).
  void show_figure(const workbench::Figure& figure);
  /// Draws an empty figure whose title says it could not be computed and `why`.
  void show_not_computed(const std::string& why);
  /// How many times a figure was drawn.
  int draws() const noexcept { return draws_; }
  QCustomPlot* plot() const noexcept { return plot_; }

 private:
  std::string figure_id_;
  QCustomPlot* plot_;
  int draws_{0};
};

}  // namespace decotune::gui
