// The export dialog (app/gui/export_dialog.hpp): every format, the folder formats px4-module and
// ardupilot-library too, writes the bytes `decotune export` writes, c-header with the
// implementation beside it, and px4-params for the vehicle id chosen as --vehicle-id; the preview
// is the text written; Export keeps the dialog open and lists the files written; a set failing an
// error-severity rule is refused (nothing written) unless Force; a path that cannot be written
// reports why and leaves nothing.
#include "export_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDir>
#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QtTest>
#include <clocale>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "decotune/presets/presets.hpp"
#include "export.hpp"

using decotune::cli::ExportFormat;
using decotune::gui::ExportDialog;
namespace presets = decotune::presets;

namespace {

struct CliRun {
  int code;
  std::string out, err;
};

/// `decotune args...` run in process.
CliRun run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "decotune");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = decotune::cli::run(static_cast<int>(argv.size()), argv.data(), out, err);
  return {code, out.str(), err.str()};
}

QByteArray read_all(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return f.readAll();
}

QStringList entries(const QString& dir) {
  return QDir(dir).entryList(QDir::AllEntries | QDir::NoDotAndDotDot | QDir::Hidden, QDir::Name);
}

const ExportFormat kFormats[] = {ExportFormat::kCHeader,   ExportFormat::kJson,
                                 ExportFormat::kPx4Params, ExportFormat::kArduPilotParam,
                                 ExportFormat::kPx4Module, ExportFormat::kArduPilotLibrary};

/// The files a folder format writes into its folder, by name.
QStringList folder_files(ExportFormat f) {
  if (f == ExportFormat::kPx4Module) {
    return {"CMakeLists.txt",      "Kconfig",    "decotune_estimators.c", "decotune_estimators.h",
            "decotune_module.cpp", "module.yaml"};
  }
  return {"AP_Decotune.cpp", "AP_Decotune.h", "decotune_estimators.cpp", "decotune_estimators.h"};
}

const char* file_name(ExportFormat f) {
  switch (f) {
    case ExportFormat::kCHeader:
      return "params.h";
    case ExportFormat::kJson:
      return "params.json";
    case ExportFormat::kPx4Params:
      return "vehicle.params";
    case ExportFormat::kArduPilotParam:
      return "vehicle.param";
    case ExportFormat::kPx4Module:  // folders
      return "decotune";
    case ExportFormat::kArduPilotLibrary:
      return "AP_Decotune";
  }
  return "out";
}

/// The paper preset with k1 = 0: fails corrector.range.k1 and corrector.hurwitz (errors).
std::string failing_preset_yaml() {
  presets::Preset p = presets::load_preset("paper");
  p.name = "k1-zero";
  for (auto& ch : p.estimators.channels) ch.corrector.k1 = 0.0;
  return presets::to_yaml(p);
}

}  // namespace

class ExportDialogTest : public QObject {
  Q_OBJECT

 private slots:
  void everyFormatWritesWhatTheCommandLineWrites() {
    const presets::Preset paper = presets::load_preset("paper");
    for (ExportFormat f : kFormats) {
      const std::string format(to_string(f));
      QTemporaryDir gui_dir, cli_dir;
      QVERIFY(gui_dir.isValid() && cli_dir.isValid());
      // Into a folder that does not exist yet, as --out may name one.
      const QString gui_path = gui_dir.filePath(QString("fw/") + file_name(f));
      const QString cli_path = cli_dir.filePath(QString("fw/") + file_name(f));

      ExportDialog dialog(paper, "paper");
      dialog.set_format(f);
      QCOMPARE(dialog.format_box()->currentText(), QString::fromStdString(format));
      QVERIFY(dialog.refusal_label()->isHidden());
      QString error;
      QVERIFY2(dialog.export_to(gui_path, &error), qPrintable(error));
      const CliRun r = run_cli(
          {"export", "--preset", "paper", "--format", format, "--out", cli_path.toStdString()});
      QVERIFY2(r.code == 0, r.err.c_str());

      const bool folder = decotune::cli::writes_folder(f);
      const QStringList expected =
          f == ExportFormat::kCHeader
              ? QStringList{"decotune_estimators.c", "decotune_estimators.h", file_name(f)}
              : QStringList{file_name(f)};
      QCOMPARE(entries(gui_dir.filePath("fw")), expected);  // no temporary file left
      QCOMPARE(entries(cli_dir.filePath("fw")), expected);
      // A folder format's files are in the folder --out names.
      const QString sub = folder ? QString("fw/") + file_name(f) + "/" : QString("fw/");
      const QStringList files = folder ? folder_files(f) : expected;
      if (folder) {
        QCOMPARE(entries(gui_dir.filePath(sub)), files);
        QCOMPARE(entries(cli_dir.filePath(sub)), files);
      }
      for (const QString& name : files) {
        const QByteArray written = read_all(gui_dir.filePath(sub + name));
        QVERIFY(!written.isEmpty());
        QCOMPARE(written, read_all(cli_dir.filePath(sub + name)));
      }
      // The dialog reports the paths the command line prints, in its order.
      QString cli_lines;
      for (const QString& p : dialog.written()) {
        cli_lines += "wrote " + QString(p).replace(gui_dir.path(), cli_dir.path()) + "\n";
      }
      QCOMPARE(cli_lines, QString::fromStdString(r.out));
      // ... and says so in its status line.
      QCOMPARE(dialog.status_label()->text(),
               dialog.written().size() == 1
                   ? "Wrote " + dialog.written().front() + "."
                   : QString("Wrote %1 files:\n").arg(dialog.written().size()) +
                         QStringList(dialog.written().begin(), dialog.written().end()).join("\n"));
      // The preview is what went into the output file (for c-header the parameter header; for
      // a folder the file that names the parameters, module.yaml or AP_Decotune.cpp, written
      // last).
      QCOMPARE(dialog.preview()->toPlainText().toUtf8(), read_all(dialog.written().back()));
      if (!folder) QCOMPARE(dialog.written().back(), gui_path);
    }
  }

  void theFolderFormatsAskForAFolder() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ExportDialog dialog(presets::load_preset("paper"), "paper");
    dialog.path_edit()->setText(dir.filePath("decotune_params.h"));
    dialog.set_format(ExportFormat::kPx4Module);
    // The proposed name follows: the module's folder name in a PX4 tree.
    QCOMPARE(dialog.path_edit()->text(), dir.filePath("decotune"));
    QVERIFY(dialog.preview_label()->text().startsWith("Preview of module.yaml"));
    QVERIFY(dialog.preview()->toPlainText().contains("module_name: decotune\n"));
    QVERIFY(dialog.export_button()->isEnabled());
    dialog.set_format(ExportFormat::kArduPilotLibrary);
    QCOMPARE(dialog.path_edit()->text(), dir.filePath("AP_Decotune"));
    QVERIFY(dialog.preview_label()->text().startsWith("Preview of AP_Decotune.cpp"));
    QVERIFY(dialog.preview()->toPlainText().contains("AP_GROUPINFO(\"TS\", 1, AP_Decotune"));
    // A file is not a folder: said, and Export is off.
    const QString file = dir.filePath("afile");
    {
      QFile f(file);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("x\n");
    }
    dialog.path_edit()->setText(file);
    QVERIFY(!dialog.export_button()->isEnabled());
    QVERIFY2(dialog.status_label()->text().contains("Output folder: expected a folder"),
             qPrintable(dialog.status_label()->text()));
    // An existing folder takes the files.
    dialog.path_edit()->setText(dir.path());
    QVERIFY(dialog.export_button()->isEnabled());
    QString error;
    QVERIFY2(dialog.export_to(dir.path(), &error), qPrintable(error));
    QCOMPARE(entries(dir.path()),
             QStringList({"AP_Decotune.cpp", "AP_Decotune.h", "afile", "decotune_estimators.cpp",
                          "decotune_estimators.h"}));
  }

  void thePx4ParamsFileIsForTheChosenVehicle() {
    ExportDialog dialog(presets::load_preset("paper"), "paper");
    QSpinBox* id = dialog.vehicle_id_box();
    QCOMPARE(id->value(), 1);  // --vehicle-id's default
    QCOMPARE(id->minimum(), 1);
    QCOMPARE(id->maximum(), 255);
    QVERIFY(id->isHidden());  // c-header: no vehicle
    dialog.set_format(ExportFormat::kPx4Params);
    QVERIFY(!id->isHidden());
    QVERIFY(dialog.preview()->toPlainText().contains("\n1\t1\tDECO_TS\t"));
    id->setValue(42);
    QVERIFY(dialog.preview()->toPlainText().startsWith(
        "# Onboard parameters for Vehicle 42, exported by decotune"));
    QVERIFY(dialog.preview()->toPlainText().contains("\n42\t1\tDECO_TS\t"));

    QTemporaryDir gui_dir, cli_dir;
    QVERIFY(gui_dir.isValid() && cli_dir.isValid());
    QString error;
    QVERIFY2(dialog.export_to(gui_dir.filePath("v.params"), &error), qPrintable(error));
    const CliRun r = run_cli({"export", "--preset", "paper", "--format", "px4-params", "--out",
                              cli_dir.filePath("v.params").toStdString(), "--vehicle-id", "42"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QCOMPARE(read_all(gui_dir.filePath("v.params")), read_all(cli_dir.filePath("v.params")));

    // The other formats name no vehicle: the id is hidden and not passed (export_files refuses
    // a --vehicle-id with them).
    for (ExportFormat f : kFormats) {
      if (f == ExportFormat::kPx4Params) continue;
      dialog.set_format(f);
      QVERIFY(id->isHidden());
      QVERIFY(!dialog.preview()->toPlainText().isEmpty());
      const QString out = gui_dir.filePath(QString("other/") + file_name(f));
      QVERIFY2(dialog.export_to(out, &error), qPrintable(error));
    }
  }

  void exportKeepsTheDialogOpenAndListsTheFilesWritten() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    ExportDialog dialog(presets::load_preset("paper"), "paper");
    dialog.show();
    QVERIFY(QTest::qWaitForWindowExposed(&dialog));
    dialog.set_format(ExportFormat::kPx4Module);
    const QString folder = dir.filePath("decotune");
    dialog.path_edit()->setText(folder);
    dialog.export_button()->click();
    QVERIFY(dialog.isVisible());  // not closed: the status line says what was written
    QCOMPARE(dialog.written().size(), std::size_t{6});
    const QString status = dialog.status_label()->text();
    QVERIFY2(status.startsWith("Wrote 6 files:\n"), qPrintable(status));
    for (const QString& name : folder_files(ExportFormat::kPx4Module)) {
      QVERIFY2(status.contains(QDir(folder).filePath(name)), qPrintable(status));
    }
    // The next export, the parameter file for the module, from the same dialog.
    dialog.set_format(ExportFormat::kPx4Params);
    dialog.path_edit()->setText(dir.filePath("decotune.params"));
    dialog.export_button()->click();
    QVERIFY(dialog.isVisible());
    QCOMPARE(dialog.status_label()->text(), "Wrote " + dir.filePath("decotune.params") + ".");
  }

  void thePreviewFollowsTheFormatAndTheProposedNameToo() {
    ExportDialog dialog(presets::load_preset("paper"), "paper");
    QVERIFY(dialog.path_edit()->text().endsWith("decotune_params.h"));
    QVERIFY(dialog.preview()->toPlainText().contains("#define DECO_X_CORRECTOR"));
    QVERIFY(dialog.export_button()->isEnabled());
    dialog.set_format(ExportFormat::kArduPilotParam);
    QVERIFY(dialog.path_edit()->text().endsWith("decotune.param"));
    QVERIFY(dialog.preview()->toPlainText().contains("DECO_X_K1,1\n"));
    dialog.path_edit()->setText("/tmp/my-own.param");
    dialog.set_format(ExportFormat::kJson);
    QCOMPARE(dialog.path_edit()->text(), QString("/tmp/my-own.param"));  // the user's name stays
    QVERIFY(dialog.preview()->toPlainText().startsWith("{"));
    // A folder is not a file name: said, and Export is off.
    dialog.path_edit()->setText(QDir::tempPath());
    QVERIFY(!dialog.export_button()->isEnabled());
    QVERIFY2(dialog.status_label()->text().contains("expected a file name"),
             qPrintable(dialog.status_label()->text()));
  }

  void aFailingSetIsRefusedUnlessForced() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString preset_path = dir.filePath("k1zero.yaml");
    {
      QFile f(preset_path);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write(QByteArray::fromStdString(failing_preset_yaml()));
    }
    const presets::Preset failing = presets::load_preset(preset_path.toStdString());
    ExportDialog dialog(failing, preset_path);
    QVERIFY(!dialog.refusal_label()->isHidden());
    QVERIFY2(dialog.refusal_label()->text().contains("x corrector.range.k1: value 0, expected > 0"),
             qPrintable(dialog.refusal_label()->text()));
    QVERIFY(!dialog.force_box()->isHidden());
    QVERIFY(!dialog.export_button()->isEnabled());

    const QString out = dir.filePath("fw/decotune_params.h");
    QString error;
    QVERIFY(!dialog.export_to(out, &error));
    QVERIFY2(error.contains("corrector.hurwitz"), qPrintable(error));
    QCOMPARE(entries(dir.path()), QStringList{"k1zero.yaml"});  // nothing written, no folder

    dialog.force_box()->setChecked(true);
    QVERIFY(dialog.export_button()->isEnabled());
    QVERIFY(dialog.preview()->toPlainText().contains("EXPORTED WITH --force"));
    QVERIFY2(dialog.export_to(out, &error), qPrintable(error));
    QTemporaryDir cli_dir;
    const QString cli_out = cli_dir.filePath("decotune_params.h");
    const CliRun r = run_cli({"export", "--preset", preset_path.toStdString(), "--format",
                              "c-header", "--out", cli_out.toStdString(), "--force"});
    QVERIFY2(r.code == 0, r.err.c_str());
    QCOMPARE(read_all(out), read_all(cli_out));
  }

  void aSetEditedInTheWindowSaysSoInItsProvenance() {
    // The header and the JSON name the source; a set that is no longer the source's (a
    // parameter edited, a tuning accepted) must not pass for it with only another hash.
    auto recorded_source = [](const presets::Preset& p, const QString& source) {
      ExportDialog dialog(p, source);
      dialog.set_format(ExportFormat::kJson);
      const QJsonDocument doc = QJsonDocument::fromJson(dialog.preview()->toPlainText().toUtf8());
      return doc.object().value("preset_source").toString();
    };
    const presets::Preset paper = presets::load_preset("paper");
    presets::Preset edited = paper;
    edited.estimators[decotune::Channel::kZ].corrector.k2 *= 2.0;
    QCOMPARE(recorded_source(paper, "paper"), QString("paper"));
    QCOMPARE(recorded_source(edited, "paper"), QString("paper (edited in decotune-gui)"));

    // A file: as loaded it is the file; edited it says so; once saved it is the file again.
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString path = dir.filePath("mine.yaml");
    auto write = [&path](const presets::Preset& p) {
      QFile f(path);
      QVERIFY(f.open(QIODevice::WriteOnly | QIODevice::Truncate));
      f.write(QByteArray::fromStdString(presets::to_yaml(p)));
    };
    write(paper);
    const presets::Preset loaded = presets::load_preset(path.toStdString());
    QCOMPARE(recorded_source(loaded, path), path);
    presets::Preset tuned = loaded;
    tuned.estimators[decotune::Channel::kX].observer.k3 = 7.5;
    QCOMPARE(recorded_source(tuned, path), path + " (edited in decotune-gui)");
    ExportDialog header(tuned, path);
    QVERIFY2(header.preview()->toPlainText().contains("(from " + path +
                                                      " (edited in decotune-gui), content hash"),
             qPrintable(header.preview()->toPlainText().left(400)));
    write(tuned);
    QCOMPARE(recorded_source(presets::load_preset(path.toStdString()), path), path);

    // A source that can no longer be read is not vouched for.
    QVERIFY(QFile::remove(path));
    QCOMPARE(recorded_source(tuned, path),
             path + " (could not be read again; the set may differ from it)");
  }

  void aSetTheFormatCannotCarryIsRefusedWithTheReason() {
    // c1 = k1 eps_c^(rho - 3) beyond float's range on channel y: the firmware cannot run it.
    presets::Preset p = presets::load_preset("paper");
    p.estimators[decotune::Channel::kY].corrector.eps_c = 1e-14;
    ExportDialog dialog(p, "tiny-eps");
    QVERIFY(dialog.preview()->toPlainText().isEmpty());
    QVERIFY2(dialog.status_label()->text().contains("channel y corrector: the derived constant c1"),
             qPrintable(dialog.status_label()->text()));
    QVERIFY(!dialog.export_button()->isEnabled());
    QTemporaryDir dir;
    QString error;
    QVERIFY(!dialog.export_to(dir.filePath("fw/decotune_params.h"), &error));
    QVERIFY2(error.contains("beyond float's range"), qPrintable(error));
    QVERIFY(entries(dir.path()).isEmpty());
  }

  // The window runs with the C library's locale from the environment (QApplication calls
  // setlocale(LC_ALL, "")): under a comma locale the export still writes '.'.
  void theExportWritesDecimalPointsUnderACommaLocale() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const std::string previous = std::setlocale(LC_ALL, nullptr);
    const char* old_locpath = std::getenv("LOCPATH");
    const std::string saved_locpath = old_locpath != nullptr ? old_locpath : "";
    if (std::setlocale(LC_NUMERIC, "de_DE.UTF-8") == nullptr) {
      QDir().mkpath(dir.filePath("locales"));
      const std::string cmd = "localedef -i de_DE -f UTF-8 '" +
                              dir.filePath("locales/de_DE.UTF-8").toStdString() +
                              "' > /dev/null 2>&1";
      if (std::system(cmd.c_str()) == 0) {
        ::setenv("LOCPATH", dir.filePath("locales").toLocal8Bit().constData(), 1);
      }
    }
    const bool comma = std::setlocale(LC_NUMERIC, "de_DE.UTF-8") != nullptr;
    char probe[16] = "";
    if (comma) std::snprintf(probe, sizeof probe, "%g", 0.5);
    QString error;
    bool exported = false;
    QString preview;
    if (comma) {
      ExportDialog dialog(presets::load_preset("paper"), "paper");
      dialog.set_format(ExportFormat::kCHeader);
      preview = dialog.preview()->toPlainText();
      exported = dialog.export_to(dir.filePath("fw/decotune_params.h"), &error);
    }
    std::setlocale(LC_ALL, previous.c_str());
    if (old_locpath != nullptr) {
      ::setenv("LOCPATH", saved_locpath.c_str(), 1);
    } else {
      ::unsetenv("LOCPATH");
    }
    if (!comma) QSKIP("no de_DE.UTF-8 locale and localedef could not make one");
    QCOMPARE(QString(probe), QString("0,5"));  // the locale was in force
    QVERIFY2(exported, qPrintable(error));
    const QString header = QString::fromUtf8(read_all(dir.filePath("fw/decotune_params.h")));
    QVERIFY(header.contains("#define DECO_SAMPLE_PERIOD_S 0.00999999978f\n"));
    QVERIFY(header.contains("  { 1.0f, 30.0f, 0.100000001f, 0.833333313f, \\\n"));
    QVERIFY(header.contains("Ts = 0.01 s"));
    QVERIFY(!header.contains(QRegularExpression("[0-9],[0-9]")));
    QCOMPARE(preview, header);
  }

  void aPathThatCannotBeWrittenReportsWhyAndLeavesNothing() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString blocker = dir.filePath("not-a-folder");
    {
      QFile f(blocker);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("a file where the export wants a folder\n");
    }
    ExportDialog dialog(presets::load_preset("paper"), "paper");
    for (ExportFormat f : kFormats) {
      dialog.set_format(f);
      for (const QString& path : {blocker + "/decotune_params.h", blocker + "/deeper/out.h"}) {
        QString error;
        QVERIFY(!dialog.export_to(path, &error));
        QVERIFY2(error.contains("not-a-folder"), qPrintable(error));
        QCOMPARE(dialog.status_label()->text(), error);
        QVERIFY(dialog.written().empty());
        QCOMPARE(entries(dir.path()), QStringList{"not-a-folder"});
      }
    }
    // The implementation files' own names cannot take the parameter header.
    dialog.set_format(ExportFormat::kCHeader);
    QString error;
    QVERIFY(!dialog.export_to(dir.filePath("decotune_estimators.h"), &error));
    QVERIFY2(error.contains("decotune_estimators.h"), qPrintable(error));
    QCOMPARE(entries(dir.path()), QStringList{"not-a-folder"});
  }
};

QTEST_MAIN(ExportDialogTest)
#include "export_dialog_test.moc"
