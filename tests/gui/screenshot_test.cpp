// `decotune-gui --preset paper --screenshot FILE` in a real X window (xvfb-run), and its
// refusals of bad input.
#include <QFile>
#include <QImage>
#include <QProcess>
#include <QProcessEnvironment>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QTest>
#include <algorithm>
#include <map>
#include <utility>

namespace {

/// The environment of the test without the offscreen platform CTest sets, so the program
/// started under xvfb-run opens a window on the X server.
QProcessEnvironment real_display_environment() {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.remove("QT_QPA_PLATFORM");
  env.remove("DISPLAY");
  env.remove("WAYLAND_DISPLAY");
  return env;
}

}  // namespace

class ScreenshotTest : public QObject {
  Q_OBJECT

 private slots:
  void aScreenshotInARealWindowIsFullSizeAndNotBlank() {
    const QString xvfb = QStandardPaths::findExecutable("xvfb-run");
    if (xvfb.isEmpty()) QSKIP("xvfb-run is not installed");
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString png = dir.filePath("window.png");
    QProcess p;
    p.setProcessEnvironment(real_display_environment());
    // -platform xcb: fail rather than fall back if the X server cannot be used.
    p.start(xvfb, {"-a", "-s", "-screen 0 1600x1000x24", DECOTUNE_GUI, "-platform", "xcb",
                   "--preset", "paper", "--screenshot", png});
    QVERIFY(p.waitForStarted());
    QVERIFY(p.waitForFinished(240000));
    const QByteArray err = p.readAllStandardError();
    QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 0, err.constData());

    QImage image(png);
    QVERIFY2(!image.isNull(), "the screenshot is not a readable PNG");
    QVERIFY2(image.width() >= 1280 && image.height() >= 800,
             qPrintable(QString("%1x%2").arg(image.width()).arg(image.height())));
    // Not blank: many colours (curves, text, highlighted rules), none covering nearly all of it.
    std::map<QRgb, int> counts;
    int samples = 0;
    for (int y = 0; y < image.height(); y += 2) {
      for (int x = 0; x < image.width(); x += 2) {
        ++counts[image.pixel(x, y)];
        ++samples;
      }
    }
    int largest = 0;
    for (const auto& [colour, n] : counts) largest = std::max(largest, n);
    QVERIFY2(counts.size() > 50, qPrintable(QString::number(counts.size())));
    QVERIFY2(largest < 0.9 * samples, qPrintable(QString::number(largest / double(samples))));
  }

  void badInputExitsWithTwoAndAMessage() {
    QTemporaryDir dir;
    const QString png = dir.filePath("never.png");
    // The arguments, and what the message must name.
    const QList<std::pair<QStringList, QString>> cases = {
        {{"--preset", "no-such-preset", "--screenshot", png}, "no-such-preset"},
        {{"--preset", "paper", "--scenario", "paper-flight", "--screenshot", png}, "open-loop"},
        {{"--compare", "no-such-preset", "--screenshot", png}, "no-such-preset"},
        {{"--no-such-option"}, "no-such-option"},
        {{"--tab", "time"}, "--screenshot"},
    };
    for (const auto& [args, named] : cases) {
      QProcess p;
      p.start(DECOTUNE_GUI, args);
      QVERIFY(p.waitForFinished(120000));
      QCOMPARE(p.exitCode(), 2);
      const QString err = QString::fromLocal8Bit(p.readAllStandardError());
      QVERIFY2(err.contains("decotune-gui: ") && err.contains(named), qPrintable(err));
      QVERIFY(!QFile::exists(png));
    }
  }
};

QTEST_MAIN(ScreenshotTest)
#include "screenshot_test.moc"
