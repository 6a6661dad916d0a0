// `decotune plot` and the QCustomPlot renderer it shares with the window: files of the requested
// size that show the curves, PDF, every figure for `all`, compared sets dashed in their twin's
// colour, decade ticks on log axes, NaN as a gap, and refusals that name the flag and write
// nothing.
#include <gtest/gtest.h>
#include <qcustomplot.h>

#include <QApplication>
#include <QColor>
#include <QImage>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "cli_support.hpp"
#include "decotune/presets/presets.hpp"
#include "decotune/qt/figure_view.hpp"
#include "decotune/workbench/workbench.hpp"

namespace decotune::cli {
namespace {

namespace fs = std::filesystem;

using test_support::CliRun;
using test_support::files_in;
using test_support::read_all;
using test_support::run_cli;
using test_support::TempDir;

// The tests never need a display, with or without one.
const bool kOffscreen = [] {
  qputenv("QT_QPA_PLATFORM", "offscreen");
  return true;
}();

/// What a rendered image shows: how many colours, and how many pixels are saturated colour
/// (curves; the frame, grid and text are grey).
struct ImageContent {
  std::size_t distinct_colours{0};
  long coloured_pixels{0};
};

ImageContent content_of(const QImage& image) {
  std::set<QRgb> colours;
  ImageContent c;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const QColor pixel = image.pixelColor(x, y);
      colours.insert(pixel.rgb());
      if (pixel.hsvSaturation() > 80 && pixel.value() > 60) ++c.coloured_pixels;
    }
  }
  c.distinct_colours = colours.size();
  return c;
}

/// The paper preset with another k2 and name, as a file: the set `--compare` overlays.
fs::path variant_preset(const TempDir& dir) {
  std::string text = read_all(fs::path(DECOTUNE_SOURCE_DIR) / "presets" / "paper.yaml");
  const auto swap = [&text](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  swap("name: paper", "name: softer");
  swap("k2: 30 ", "k2: 12 ");
  return dir.write("softer.yaml", text);
}

TEST(CliPlot, AllWritesEveryFigureAsAPngOfTheRequestedSizeShowingItsCurves) {
  const TempDir dir;
  const fs::path out = dir.path() / "figures";
  const CliRun r = run_cli({"plot", "--preset", "paper", "--figure", "all", "--out", out.string(),
                            "--width", "640", "--height", "400"});
  ASSERT_EQ(r.code, kExitOk) << r.err;

  std::vector<std::string> expected;
  for (const std::string& id : workbench::figure_ids()) expected.push_back(id + ".png");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(files_in(out), expected);  // and no staging folder left behind

  for (const std::string& id : workbench::figure_ids()) {
    const fs::path file = out / (id + ".png");
    EXPECT_NE(r.out.find("wrote " + file.string()), std::string::npos) << r.out;
    QImage image;
    ASSERT_TRUE(image.load(QString::fromStdString(file.string()), "PNG")) << file;
    EXPECT_EQ(image.width(), 640) << id;
    EXPECT_EQ(image.height(), 400) << id;
    const ImageContent c = content_of(image);
    // Antialiased text and lines give many shades; a blank or axes-only image has no
    // saturated pixels at all.
    EXPECT_GT(c.distinct_colours, 50u) << id;
    EXPECT_GT(c.coloured_pixels, 300) << id;
  }
}

TEST(CliPlot, OneFigureIsTheFileOutNames) {
  const TempDir dir;
  const fs::path file = dir.path() / "sub" / "bode.png";  // the missing folder is created
  const CliRun r = run_cli({"plot", "--figure", "bode-magnitude", "--out", file.string(), "--width",
                            "800", "--height", "500", "--corrector-amplitude", "0.5"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(files_in(dir.path() / "sub"), std::vector<std::string>{"bode.png"});
  QImage image;
  ASSERT_TRUE(image.load(QString::fromStdString(file.string())));
  EXPECT_EQ(image.size(), QSize(800, 500));
  EXPECT_GT(content_of(image).coloured_pixels, 300);
}

TEST(CliPlot, PdfStartsWithThePdfHeaderWithOrWithoutFormat) {
  const TempDir dir;
  const fs::path a = dir.path() / "errors.pdf";
  CliRun r =
      run_cli({"plot", "--figure", "estimate-errors", "--format", "pdf", "--out", a.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(read_all(a).substr(0, 5), "%PDF-");

  const fs::path b = dir.path() / "damping.pdf";  // the extension chooses the format
  r = run_cli({"plot", "--figure", "damping", "--out", b.string()});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  const std::string pdf = read_all(b);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
}

TEST(CliPlot, CompareOverlaysTheSecondPresetOnEveryFigure) {
  const TempDir dir;
  const fs::path out = dir.path() / "compared";
  const CliRun r = run_cli({"plot", "--compare", variant_preset(dir).string(), "--out",
                            out.string(), "--width", "500", "--height", "350"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  EXPECT_EQ(files_in(out).size(), workbench::figure_ids().size());
}

// The folders are made before the work, so a set the analysis refuses (k1 = 0) must take them
// away again; a folder that was there keeps what it had, and no staging folder is left in it.
TEST(CliPlot, ASetTheAnalysisRefusesLeavesNoFolderAndNoStagingBehind) {
  const TempDir dir;
  std::string text = read_all(fs::path(DECOTUNE_SOURCE_DIR) / "presets" / "paper.yaml");
  text.replace(text.find("k1: 1 "), 6, "k1: 0 ");
  const fs::path preset = dir.write("zero.yaml", text);

  const fs::path fresh = dir.path() / "new" / "deeper";
  CliRun r = run_cli({"plot", "--preset", preset.string(), "--out", fresh.string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_NE(r.err.find(preset.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "new"));

  const fs::path existing = dir.path() / "existing";
  fs::create_directories(existing);
  dir.write("existing/keep.txt", "mine\n");
  r = run_cli({"plot", "--preset", preset.string(), "--out", existing.string()});
  EXPECT_EQ(r.code, kExitBadInput);
  EXPECT_EQ(files_in(existing), std::vector<std::string>{"keep.txt"});
}

struct Refusal {
  const char* name;
  std::vector<std::string> args;  ///< after "plot"; "OUT" is replaced by a path in the folder
  const char* flag;               ///< what the message must name
};

// What a failing test prints for its parameter.
void PrintTo(const Refusal& r, std::ostream* os) { *os << r.name; }

class CliPlotRefuses : public ::testing::TestWithParam<Refusal> {};

TEST_P(CliPlotRefuses, WithExitTwoAMessageNamingTheFlagAndNoFile) {
  const TempDir dir;
  const fs::path blocker = dir.write("blocker.txt", "not a folder\n");
  std::vector<std::string> args{"plot"};
  for (const std::string& a : GetParam().args) {
    if (a == "OUT") {
      args.push_back((dir.path() / "out.png").string());
    } else if (a == "OUT_DIR") {
      args.push_back((dir.path() / "all").string());
    } else if (a == "UNDER_FILE") {
      args.push_back((blocker / "out.png").string());
    } else if (a == "FILE_AS_DIR") {
      args.push_back(blocker.string());
    } else {
      args.push_back(a);
    }
  }
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.code, kExitBadInput) << r.out;
  EXPECT_NE(r.err.find(GetParam().flag), std::string::npos) << r.err;
  EXPECT_EQ(files_in(dir.path()), std::vector<std::string>{"blocker.txt"});
  EXPECT_EQ(read_all(blocker), "not a folder\n");
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, CliPlotRefuses,
    ::testing::Values(
        Refusal{"UnknownFigure", {"--figure", "bode", "--out", "OUT"}, "--figure"},
        Refusal{"FlightScenario", {"--scenario", "paper-flight", "--out", "OUT"}, "--scenario"},
        Refusal{"UnknownFormat",
                {"--figure", "damping", "--format", "svg", "--out", "OUT"},
                "--format"},
        Refusal{"FormatAgainstExtension",
                {"--figure", "damping", "--format", "pdf", "--out", "OUT"},
                "--out"},
        Refusal{"UnwritableFile", {"--figure", "damping", "--out", "UNDER_FILE"}, "--out"},
        Refusal{"UnwritableFolder", {"--out", "UNDER_FILE"}, "--out"},
        Refusal{"FileForAll", {"--figure", "all", "--out", "FILE_AS_DIR"}, "--out"},
        Refusal{"UnknownPreset", {"--preset", "papr", "--out", "OUT_DIR"}, "papr"},
        Refusal{"UnknownComparePreset", {"--compare", "tuned", "--out", "OUT_DIR"}, "tuned"},
        Refusal{"TinyWidth", {"--width", "10", "--out", "OUT_DIR"}, "--width"},
        Refusal{"NotANumberHeight", {"--height", "tall", "--out", "OUT_DIR"}, "--height"},
        Refusal{"NegativeSeed", {"--seed", "-1", "--out", "OUT_DIR"}, "--seed"},
        Refusal{"ZeroAmplitude",
                {"--corrector-amplitude", "0", "--out", "OUT_DIR"},
                "--corrector-amplitude"},
        Refusal{"NanAmplitude",
                {"--observer-amplitude", "nan", "--out", "OUT_DIR"},
                "--observer-amplitude"}),
    [](const ::testing::TestParamInfo<Refusal>& param) { return param.param.name; });

// The programs choose the offscreen platform themselves without a display, and only then.
TEST(ChoosePlatform, OffscreenOnlyWithoutADisplayAndWithoutAChoiceMade) {
  const char* const names[] = {"QT_QPA_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY"};
  std::vector<std::pair<const char*, std::optional<QByteArray>>> saved;
  for (const char* n : names) {
    saved.emplace_back(n, qEnvironmentVariableIsSet(n) ? std::optional(qgetenv(n)) : std::nullopt);
    qunsetenv(n);
  }
  const auto platform = [] { return qgetenv("QT_QPA_PLATFORM").toStdString(); };

  qt::choose_platform();
  EXPECT_EQ(platform(), "offscreen");

  qputenv("QT_QPA_PLATFORM", "minimal");
  qt::choose_platform();
  EXPECT_EQ(platform(), "minimal");

  qunsetenv("QT_QPA_PLATFORM");
  qputenv("DISPLAY", ":0");
  qt::choose_platform();
  EXPECT_FALSE(qEnvironmentVariableIsSet("QT_QPA_PLATFORM"));

  qunsetenv("DISPLAY");
  qputenv("WAYLAND_DISPLAY", "wayland-0");
  qt::choose_platform();
  EXPECT_FALSE(qEnvironmentVariableIsSet("QT_QPA_PLATFORM"));

  for (const auto& [n, v] : saved) {
    if (v) {
      qputenv(n, *v);
    } else {
      qunsetenv(n);
    }
  }
}

// draw_figure on a widget, as the window's panels call it.
class FigureView : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (QApplication::instance() == nullptr) {
      static int argc = 1;
      static char name[] = "decotune_tests";
      static char* argv[] = {name, nullptr};
      app_ = new QApplication(argc, argv);
    }
  }
  static void TearDownTestSuite() {
    delete app_;
    app_ = nullptr;
  }

  static workbench::LiveResult live_of(const presets::Preset& p) {
    workbench::Request r;
    r.estimators = p.estimators;
    r.tolerances = p.tolerances;
    r.scenario = std::get<DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
    r.scenario.duration_s = 20.0;
    return workbench::compute_live(r);
  }

  static QApplication* app_;
};
QApplication* FigureView::app_ = nullptr;

bool is_log(const QCPAxis* axis) {
  return axis->scaleType() == QCPAxis::stLogarithmic &&
         dynamic_cast<QCPAxisTickerLog*>(axis->ticker().data()) != nullptr;
}

TEST_F(FigureView, ComparedCurvesAreDashedInTheColourOfTheirTwin) {
  const TempDir dir;
  const presets::Preset paper = presets::load_preset("paper");
  const presets::Preset softer = presets::load_preset(variant_preset(dir).string());
  const workbench::LiveResult a = live_of(paper);
  const workbench::LiveResult b = live_of(softer);

  QCustomPlot plot;
  plot.resize(900, 600);
  for (const char* id : {"time-response", "bode-magnitude", "natural-frequency"}) {
    const workbench::Figure f =
        workbench::overlay(workbench::make_figure(id, a, nullptr),
                           workbench::make_figure(id, b, nullptr), paper.name, softer.name);
    qt::draw_figure(plot, f);
    ASSERT_EQ(plot.graphCount(), static_cast<int>(f.curves.size())) << id;
    const std::size_t primaries = f.curves.size() / 2;
    for (std::size_t i = 0; i < f.curves.size(); ++i) {
      const QCPGraph* g = plot.graph(static_cast<int>(i));
      EXPECT_EQ(g->name().toStdString(), f.curves[i].label);
      EXPECT_EQ(g->pen().style(), f.curves[i].compared ? Qt::DashLine : Qt::SolidLine)
          << id << " " << f.curves[i].label;
      if (f.curves[i].compared) {
        // overlay puts the compared curves after the primaries, in the same order.
        EXPECT_EQ(g->pen().color(), plot.graph(static_cast<int>(i - primaries))->pen().color())
            << id << " " << f.curves[i].label;
      }
    }
    // Distinct primaries are told apart by colour.
    std::set<QRgb> colours;
    for (std::size_t i = 0; i < primaries; ++i) {
      colours.insert(plot.graph(static_cast<int>(i))->pen().color().rgb());
    }
    EXPECT_EQ(colours.size(), primaries) << id;
    EXPECT_EQ(plot.legend->itemCount(), static_cast<int>(f.curves.size())) << id;
    EXPECT_EQ(is_log(plot.xAxis), f.log_x) << id;
    EXPECT_EQ(is_log(plot.yAxis), f.log_y) << id;
  }
  EXPECT_TRUE(is_log(plot.yAxis));  // natural-frequency: log on both axes
}

// On a plot too narrow for each twin under its primary, the legend names each quantity once in
// its colour and each set once with its line style.
TEST_F(FigureView, ANarrowOverlayGetsTheCompactLegend) {
  const TempDir dir;
  const workbench::LiveResult a = live_of(presets::load_preset("paper"));
  const workbench::LiveResult b = live_of(presets::load_preset(variant_preset(dir).string()));
  const workbench::Figure f =
      workbench::overlay(workbench::make_figure("time-response", a, nullptr),
                         workbench::make_figure("time-response", b, nullptr), "paper", "softer");
  QCustomPlot plot;
  plot.resize(320, 400);
  qt::draw_figure(plot, f);
  EXPECT_EQ(plot.graphCount(), static_cast<int>(f.curves.size()));
  EXPECT_EQ(plot.legend->itemCount(), static_cast<int>(f.curves.size() / 2 + 2));
}

TEST_F(FigureView, LogAxesShowTheDataWithATickAtEveryDecade) {
  const workbench::LiveResult live = live_of(presets::load_preset("paper"));
  QCustomPlot plot;
  plot.resize(800, 500);
  const workbench::Figure f = workbench::make_figure("natural-frequency", live, nullptr);
  qt::draw_figure(plot, f);
  for (const QCPAxis* axis : {plot.xAxis, plot.yAxis}) {
    const bool x = axis == plot.xAxis;
    for (const workbench::Curve& c : f.curves) {
      for (double v : x ? c.x : c.y) {
        if (std::isfinite(v) && v > 0.0) {
          EXPECT_TRUE(axis->range().contains(v)) << v;
        }
      }
    }
    const QVector<double> ticks = axis->tickVector();
    ASSERT_GE(ticks.size(), 2) << (x ? "x" : "y");
    for (qsizetype i = 0; i < ticks.size(); ++i) {
      const double exponent = std::log10(ticks[i]);
      EXPECT_NEAR(exponent, std::round(exponent), 1e-9) << ticks[i];
      if (i > 0) {
        EXPECT_NEAR(exponent - std::log10(ticks[i - 1]), 1.0, 1e-9);
      }
    }
  }
}

TEST_F(FigureView, NanAndNonPositiveValuesOnALogAxisBreakTheLine) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  workbench::Figure f;
  f.id = "test";
  f.title = "gaps";
  f.log_y = true;
  f.curves.push_back({"a", {1, 2, 3, 4, 5, 6}, {1.0, 2.0, nan, 3.0, -1.0, 4.0}});
  QCustomPlot plot;
  plot.resize(400, 300);
  qt::draw_figure(plot, f);
  ASSERT_EQ(plot.graphCount(), 1);
  const auto data = plot.graph(0)->data();
  ASSERT_EQ(data->size(), 6);
  std::vector<bool> gaps;
  for (auto it = data->constBegin(); it != data->constEnd(); ++it) {
    gaps.push_back(std::isnan(it->value));
  }
  EXPECT_EQ(gaps, (std::vector<bool>{false, false, true, false, true, false}));
  EXPECT_GT(plot.yAxis->range().lower, 0.0);
}

TEST_F(FigureView, RedrawingReplacesTheFigureAndKeepsOneTitleAndLegend) {
  const workbench::LiveResult live = live_of(presets::load_preset("paper"));
  QCustomPlot plot;
  plot.resize(800, 500);
  const workbench::Figure time = workbench::make_figure("time-response", live, nullptr);
  const workbench::Figure unc = workbench::make_figure("uncertainty", live, nullptr);
  qt::draw_figure(plot, time);
  const int rows = plot.plotLayout()->rowCount();
  qt::draw_figure(plot, unc);
  qt::draw_figure(plot, unc);
  EXPECT_EQ(plot.plotLayout()->rowCount(), rows);
  EXPECT_EQ(plot.graphCount(), static_cast<int>(unc.curves.size()));
  EXPECT_EQ(plot.legend->itemCount(), static_cast<int>(unc.curves.size()));
  EXPECT_EQ(plot.xAxis->label().toStdString(), unc.x_label);
  auto* title = qobject_cast<QCPTextElement*>(plot.plotLayout()->element(0, 0));
  ASSERT_NE(title, nullptr);
  EXPECT_EQ(title->text().toStdString(), unc.title);
}

TEST_F(FigureView, SaveFigureNeedsAWritablePathAndLeavesNoTemporaryFile) {
  const TempDir dir;
  const workbench::LiveResult live = live_of(presets::load_preset("paper"));
  const workbench::Figure f = workbench::make_figure("uncertainty", live, nullptr);
  const fs::path blocker = dir.write("blocker.txt", "x");
  EXPECT_THROW(qt::save_figure(f, blocker / "u.png", qt::ImageFormat::kPng), std::runtime_error);
  qt::save_figure(f, dir.path() / "u.png", qt::ImageFormat::kPng, 300, 200);
  EXPECT_EQ(files_in(dir.path()), (std::vector<std::string>{"blocker.txt", "u.png"}));
  EXPECT_EQ(QImage(QString::fromStdString((dir.path() / "u.png").string())).size(),
            QSize(300, 200));
}

}  // namespace
}  // namespace decotune::cli
