// decotune-gui: the workbench window.
//
//   decotune-gui [--preset P] [--scenario S] [--compare R] [--screenshot FILE [--tab NAME]]
//
// --screenshot renders the window at 1280x800 to a PNG once the first live and extended results
// are drawn, then exits (0 when written, 1 when the set could not be computed or the file not
// written, 2 for bad input). Without a display the offscreen platform is chosen.
#include <QApplication>
#include <QCommandLineParser>
#include <QImage>
#include <QImageWriter>
#include <QPixmap>
#include <QSaveFile>
#include <QTabWidget>
#include <QTimer>
#include <cstdio>

#include "decotune/qt/figure_view.hpp"
#include "main_window.hpp"
#include "plot_area.hpp"

namespace {

int fail(const QString& message, int code) {
  std::fprintf(stderr, "decotune-gui: %s\n", message.toLocal8Bit().constData());
  return code;
}

/// Writes `image` as an 8-bit palette PNG at the highest compression, atomically.
bool write_png(const QImage& image, const QString& path, QString* why) {
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly)) {
    *why = QString("cannot write '%1': %2").arg(path, file.errorString());
    return false;
  }
  QImageWriter writer(&file, "png");
  writer.setQuality(0);  // PNG: quality 0 is the strongest zlib compression
  writer.setOptimizedWrite(true);
  // An 8-bit palette: a window of flat colours and thin curves keeps its look at a quarter of
  // the size of 32-bit pixels.
  const QImage palette = image.convertToFormat(
      QImage::Format_Indexed8, Qt::ThresholdDither | Qt::AvoidDither | Qt::PreferDither);
  if (!writer.write(palette)) {
    *why = QString("cannot write '%1': %2").arg(path, writer.errorString());
    file.cancelWriting();
    return false;
  }
  if (!file.commit()) {
    *why = QString("cannot write '%1': %2").arg(path, file.errorString());
    return false;
  }
  return true;
}

/// The tab of the plot area whose title starts with `name` (case-insensitive), or -1.
int find_tab(const QTabWidget& tabs, const QString& name) {
  for (int i = 0; i < tabs.count(); ++i) {
    if (tabs.tabText(i).remove('&').startsWith(name, Qt::CaseInsensitive)) return i;
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  decotune::qt::choose_platform();
  QApplication app(argc, argv);
  QCoreApplication::setOrganizationName("decotune");
  QCoreApplication::setApplicationName("decotune-gui");

  QCommandLineParser parser;
  parser.setApplicationDescription(
      "The decotune workbench: edit the signal corrector and uncertainty observer of a preset "
      "and see its simulation, frequency analysis and rules update live.");
  parser.addHelpOption();
  const QCommandLineOption preset({"p", "preset"},
                                  "Preset to open: a built-in name (paper) or a "
                                  "file.",
                                  "P");
  const QCommandLineOption scenario(
      {"s", "scenario"},
      "Open-loop scenario to simulate: step, gps-large-error or a double-integrator scenario "
      "file (default: the preset's own).",
      "S");
  const QCommandLineOption screenshot(
      "screenshot",
      "Render the window (1280x800) to the PNG FILE once the results are drawn, "
      "then exit.",
      "FILE");
  const QCommandLineOption tab("tab",
                               "With --screenshot: the tab to show, by the start of its "
                               "title (time, frequency, describing, tuning).",
                               "NAME");
  const QCommandLineOption compare(
      "compare", "Compare with the preset R (a built-in name or a file) on every plot.", "R");
  parser.addOptions({preset, scenario, compare, screenshot, tab});
  if (!parser.parse(QCoreApplication::arguments())) return fail(parser.errorText(), 2);
  if (parser.isSet("help")) {
    std::fputs(parser.helpText().toLocal8Bit().constData(), stdout);
    return 0;
  }
  if (!parser.positionalArguments().isEmpty()) {
    return fail(
        QString("unexpected argument '%1' (see --help)").arg(parser.positionalArguments().first()),
        2);
  }
  if (parser.isSet(tab) && !parser.isSet(screenshot)) {
    return fail("--tab needs --screenshot", 2);
  }

  decotune::gui::MainWindow window;
  if (parser.isSet(preset)) {
    if (auto why = window.document().open(parser.value(preset))) return fail(*why, 2);
  }
  if (parser.isSet(scenario)) {
    if (auto why = window.document().select_scenario(parser.value(scenario))) {
      return fail(*why, 2);
    }
  }

  if (parser.isSet(compare)) {
    if (auto why = window.document().load_reference(parser.value(compare))) return fail(*why, 2);
  }

  if (!parser.isSet(screenshot)) {
    window.show();
    return QApplication::exec();
  }

  const QString path = parser.value(screenshot);
  if (parser.isSet(tab)) {
    const int index = find_tab(*window.plots(), parser.value(tab));
    if (index < 0) return fail(QString("--tab: no tab starts with '%1'").arg(parser.value(tab)), 2);
    window.plots()->setCurrentIndex(index);
  }
  window.resize(1280, 800);
  window.show();
  int code = 1;
  // Once everything submitted is computed and the slow stage is drawn, render the whole window.
  QObject::connect(&window.controller(), &decotune::gui::LiveController::busy_changed, &app,
                   [&](bool busy) {
                     if (busy || !window.extended_drawn()) return;
                     QString why;
                     const QImage image = window.grab().toImage();
                     if (write_png(image, path, &why)) {
                       code = 0;
                     } else {
                       fail(why, 1);
                     }
                     QApplication::quit();
                   });
  QObject::connect(&window, &decotune::gui::MainWindow::computation_failed, &app,
                   [&](const QString& message) {
                     fail("cannot compute the preset: " + message, 1);
                     QApplication::quit();
                   });
  QTimer::singleShot(300000, &app, [&] {
    fail("timed out waiting for the results", 1);
    QApplication::quit();
  });
  QApplication::exec();
  return code;
}
