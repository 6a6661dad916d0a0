// The workbench window's edit-to-redraw path (issue 7: a 60 s double-integrator scenario redraws
// within 100 ms of an edit): the paper preset on gps-large-error, channel x, its k2 edited
// between two values so that every iteration recomputes. Measured in its parts, the way the
// window runs them: compute_live (simulation, quasi-linear analysis, every channel's rules),
// make_figure for the seven live figures, and draw_figure into seven QCustomPlot widgets tiling
// a 1280 x 800 window on the offscreen platform (replot, then the paint event); then the sum in
// one loop, the same with a compared set overlaid, and the extended stage the window runs
// after the redraw. Results: docs/performance.md.
#include <benchmark/benchmark.h>
#include <qcustomplot.h>

#include <QApplication>
#include <QGridLayout>
#include <QWidget>
#include <memory>
#include <string>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "decotune/qt/figure_view.hpp"
#include "decotune/workbench/workbench.hpp"

namespace {

using namespace decotune;

workbench::Request paper_request() {
  const presets::Preset p = presets::load_preset("paper");
  workbench::Request r;
  r.estimators = p.estimators;
  r.tolerances = p.tolerances;
  r.scenario = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  r.corrector_amplitude = p.tolerances.corrector_amplitude;
  r.observer_amplitude = p.tolerances.observer_amplitude;
  return r;
}

/// The request after the i-th edit: k2 of the scenario's channel alternates between the
/// paper's 30 and 31.
workbench::Request edited(const workbench::Request& base, std::int64_t i) {
  workbench::Request r = base;
  r.estimators[r.scenario.channel].corrector.k2 += static_cast<double>(i % 2);
  return r;
}

const std::vector<std::string>& live_ids() {
  static const std::vector<std::string> ids = [] {
    std::vector<std::string> v;
    for (const std::string& id : workbench::figure_ids()) {
      if (!workbench::needs_extended(id)) v.push_back(id);
    }
    return v;
  }();
  return ids;
}

std::vector<workbench::Figure> live_figures(const workbench::LiveResult& live) {
  std::vector<workbench::Figure> figures;
  for (const std::string& id : live_ids()) {
    figures.push_back(workbench::make_figure(id, live, nullptr));
  }
  return figures;
}

/// A shown 1280 x 800 window with one plot per live figure, 4 x 2.
class PlotWindow {
 public:
  PlotWindow() {
    window_.resize(1280, 800);
    auto* grid = new QGridLayout(&window_);
    grid->setContentsMargins(0, 0, 0, 0);
    grid->setSpacing(0);
    for (std::size_t i = 0; i < live_ids().size(); ++i) {
      auto* plot = new QCustomPlot(&window_);
      grid->addWidget(plot, static_cast<int>(i / 4), static_cast<int>(i % 4));
      plots_.push_back(plot);
    }
    window_.show();
    QApplication::processEvents();
  }
  /// draw_figure (which replots) for every plot, then the paint events that put them on screen.
  void draw(const std::vector<workbench::Figure>& figures) {
    for (std::size_t i = 0; i < plots_.size(); ++i) qt::draw_figure(*plots_[i], figures[i]);
    QApplication::processEvents();
  }
  [[nodiscard]] int graphs() const { return plots_.front()->graphCount(); }

 private:
  QWidget window_;
  std::vector<QCustomPlot*> plots_;
};

void BM_ComputeLive(benchmark::State& state) {
  const workbench::Request base = paper_request();
  std::int64_t i = 0;
  for (auto _ : state) {
    const workbench::LiveResult live = workbench::compute_live(edited(base, i++));
    benchmark::DoNotOptimize(live.trace.t.data());
  }
  state.counters["samples"] = static_cast<double>(workbench::compute_live(base).trace.t.size());
}

void BM_ComputeLiveWithRuleCache(benchmark::State& state) {
  const workbench::Request base = paper_request();
  workbench::RuleCache cache;
  std::int64_t i = 0;
  for (auto _ : state) {
    const workbench::LiveResult live = workbench::compute_live(edited(base, i++), &cache);
    benchmark::DoNotOptimize(live.trace.t.data());
  }
}

void BM_MakeLiveFigures(benchmark::State& state) {
  const workbench::LiveResult live = workbench::compute_live(paper_request());
  for (auto _ : state) {
    const std::vector<workbench::Figure> figures = live_figures(live);
    benchmark::DoNotOptimize(figures.data());
  }
  state.counters["figures"] = static_cast<double>(live_ids().size());
}

void BM_DrawLiveFigures(benchmark::State& state) {
  const workbench::Request base = paper_request();
  // Two results drawn in turn, so that every draw changes what each plot shows.
  const std::vector<workbench::Figure> figures[2] = {
      live_figures(workbench::compute_live(edited(base, 0))),
      live_figures(workbench::compute_live(edited(base, 1)))};
  PlotWindow window;
  std::int64_t i = 0;
  for (auto _ : state) window.draw(figures[i++ % 2]);
  state.counters["graphs_in_first_plot"] = window.graphs();
}

// One figure on one plot of the window's tile size (320 x 400), by its place in live_ids().
void BM_DrawOneFigure(benchmark::State& state) {
  const workbench::Request base = paper_request();
  const auto k = static_cast<std::size_t>(state.range(0));
  const workbench::Figure figures[2] = {
      workbench::make_figure(live_ids()[k], workbench::compute_live(edited(base, 0)), nullptr),
      workbench::make_figure(live_ids()[k], workbench::compute_live(edited(base, 1)), nullptr)};
  QCustomPlot plot;
  plot.resize(320, 400);
  plot.show();
  QApplication::processEvents();
  std::int64_t i = 0;
  for (auto _ : state) {
    qt::draw_figure(plot, figures[i++ % 2]);
    QApplication::processEvents();
  }
  state.SetLabel(live_ids()[k]);
}

void BM_EditToRedraw(benchmark::State& state) {
  const workbench::Request base = paper_request();
  PlotWindow window;
  std::int64_t i = 0;
  for (auto _ : state) {
    const workbench::LiveResult live = workbench::compute_live(edited(base, i++));
    window.draw(live_figures(live));
  }
}

// Compare mode: the edited set is recomputed, the reference set's result is kept (it did not
// change), every figure carries both sets' curves.
void BM_EditToRedrawCompared(benchmark::State& state) {
  const workbench::Request base = paper_request();
  workbench::Request reference_request = base;
  reference_request.estimators[base.scenario.channel].corrector.k2 = 12.0;
  const workbench::LiveResult reference = workbench::compute_live(reference_request);
  PlotWindow window;
  std::int64_t i = 0;
  for (auto _ : state) {
    const workbench::LiveResult live = workbench::compute_live(edited(base, i++));
    std::vector<workbench::Figure> figures;
    for (const std::string& id : live_ids()) {
      figures.push_back(workbench::overlay(workbench::make_figure(id, live, nullptr),
                                           workbench::make_figure(id, reference, nullptr), "edited",
                                           "reference"));
    }
    window.draw(figures);
  }
  state.counters["graphs_in_first_plot"] = window.graphs();
}

void BM_ComputeExtended(benchmark::State& state) {
  const workbench::Request base = paper_request();
  std::int64_t i = 0;
  for (auto _ : state) {
    const auto extended = workbench::compute_extended(edited(base, i++));
    benchmark::DoNotOptimize(extended->chatter.ts.data());
  }
}

BENCHMARK(BM_ComputeLive)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ComputeLiveWithRuleCache)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MakeLiveFigures)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DrawLiveFigures)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DrawOneFigure)->DenseRange(0, 6)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditToRedraw)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EditToRedrawCompared)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ComputeExtended)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // The same platform on every machine, display or not, so runs compare.
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
