#pragma once
// The plots of the window, on tabbed pages: the time response, the estimate errors and the
// uncertainty; the Bode magnitude and phase of every quasi-linear path at the amplitudes of two
// sliders (corrector A_c1, observer A_o) beside natural frequency and damping against amplitude;
// the describing function against identification by simulation and the chatter against Ts.
// Every figure comes from the workbench library (make_figure, overlay for the compared set).
#include <QString>
#include <QTabWidget>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "decotune/engine/parameters.hpp"
#include "live_controller.hpp"

class QLabel;
class QSlider;

namespace decotune::gui {

class PlotPanel;

class PlotArea : public QTabWidget {
  Q_OBJECT

 public:
  explicit PlotArea(QWidget* parent = nullptr);

  /// Legend tags of the current and the compared set (used by the next draw).
  void set_tags(QString current, QString reference);
  /// Draws the figures of the fast stage (those that need the extended stage keep theirs until
  /// show_extended()).
  void show_live(const LiveUpdate& update);
  /// Draws the figures of the slow stage, with the fast stage last shown.
  void show_extended(const ExtendedUpdate& update);
  /// Empties every figure (or only those of the slow stage), whose titles then say that the set
  /// could not be computed and `why`: nothing of an earlier set stays on show, the compared
  /// set's curves included.
  void show_not_computed(const QString& why, bool extended_only);

  /// Shows the amplitudes of the Bode plots (without emitting amplitudes_requested); the units
  /// are the channel's. Moving one slider then requests its own new amplitude with the other
  /// one exactly as given here.
  void set_amplitudes(double corrector, double observer, Channel channel);
  QSlider* corrector_amplitude_slider() const noexcept { return corrector_slider_; }
  QSlider* observer_amplitude_slider() const noexcept { return observer_slider_; }
  /// Slider positions of an amplitude: 1e-4 .. 1e2 in 0.05 decades.
  static int amplitude_position(double amplitude);
  static double amplitude_value(int position);

  PlotPanel* panel(const std::string& figure_id) const;
  const std::vector<PlotPanel*>& panels() const noexcept { return panels_; }

 signals:
  void amplitudes_requested(double corrector, double observer);

 private:
  void draw(PlotPanel* panel, const workbench::LiveResult& live,
            const workbench::ExtendedResult* extended, const workbench::LiveResult* reference_live,
            const workbench::ExtendedResult* reference_extended);
  QWidget* amplitude_controls();
  void amplitude_moved(bool corrector, int position);

  std::vector<PlotPanel*> panels_;
  std::map<std::string, PlotPanel*, std::less<>> by_id_;
  QString current_tag_, reference_tag_;
  LiveUpdate last_live_;
  QSlider* corrector_slider_{nullptr};
  QSlider* observer_slider_{nullptr};
  QLabel* corrector_label_{nullptr};
  QLabel* observer_label_{nullptr};
  Channel channel_{Channel::kX};
  double corrector_amplitude_{1.0};  ///< A_c1 (m or rad), as last set
  double observer_amplitude_{0.1};   ///< A_o (m/s or rad/s), as last set
};

}  // namespace decotune::gui
