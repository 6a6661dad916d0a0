// The workbench window driven through its widgets: an edit reaches the rules and the plots, fast
// edits give one result for the last of them, undo/redo restores values and results, presets
// round-trip through files, a compared set is overlaid dashed, and bad files change nothing.
#include "main_window.hpp"
#include "verification_panel.hpp"

#include <qcustomplot.h>

#include <QCheckBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSignalSpy>
#include <QSlider>
#include <QSpinBox>
#include <QTableWidget>
#include <QTemporaryDir>
#include <QTest>
#include <QUndoStack>
#include <memory>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "export_dialog.hpp"
#include "number_box.hpp"
#include "parameter_editor.hpp"
#include "plot_area.hpp"
#include "plot_panel.hpp"
#include "rule_panel.hpp"
#include "tune_job.hpp"
#include "tuning_panel.hpp"

using decotune::Channel;
using decotune::gui::Field;
using decotune::gui::MainWindow;

namespace {

constexpr int kTimeoutMs = 120000;

/// Waits until the latest edit's fast and slow stages are drawn and nothing is pending.
#define SETTLE(w) \
  QTRY_VERIFY_WITH_TIMEOUT((w).controller().is_idle() && (w).extended_drawn(), kTimeoutMs)

/// Every point of every graph of a figure's panel, in order.
std::vector<double> plotted(const MainWindow& w, const std::string& figure_id) {
  std::vector<double> values;
  QCustomPlot* plot = w.plots()->panel(figure_id)->plot();
  for (int g = 0; g < plot->graphCount(); ++g) {
    for (auto it = plot->graph(g)->data()->constBegin(); it != plot->graph(g)->data()->constEnd();
         ++it) {
      values.push_back(it->key);
      values.push_back(it->value);
    }
  }
  return values;
}

int dashed_graphs(const QCustomPlot& plot) {
  int n = 0;
  for (int g = 0; g < plot.graphCount(); ++g) {
    if (plot.graph(g)->pen().style() == Qt::DashLine) ++n;
  }
  return n;
}

/// The value shown for a rule, read back from the table.
double shown_value(const MainWindow& w, const char* id, Channel c) {
  const int row = w.rules()->row_of(id, c);
  if (row < 0) return -1.0;
  return w.rules()->table()->item(row, decotune::gui::RulePanel::kValue)->text().toDouble();
}

/// The window with the unsaved-edits question answered by the test instead of a modal box.
class AnsweringWindow : public MainWindow {
 public:
  UnsavedEdits answer{UnsavedEdits::kCancel};
  QStringList asked;  ///< the action of every question

 protected:
  UnsavedEdits ask_unsaved_edits(const QString& action) override {
    asked.append(action);
    return answer;
  }
};

}  // namespace

class MainWindowTest : public QObject {
  Q_OBJECT

 private:
  QTemporaryDir settings_dir_;
  QTemporaryDir files_;
  std::unique_ptr<MainWindow> w_;

  static double k(MainWindow& w, Channel c, Field f) {
    return decotune::gui::get(w.document().preset().estimators, c, f);
  }

 private slots:
  void initTestCase() {
    QVERIFY(settings_dir_.isValid());
    QVERIFY(files_.isValid());
    QCoreApplication::setOrganizationName("decotune-test");
    QCoreApplication::setApplicationName("decotune-gui-test");
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settings_dir_.path());
  }

  void init() {
    w_ = std::make_unique<MainWindow>();
    w_->show();
    SETTLE(*w_);
  }
  void cleanup() { w_.reset(); }

  void opensThePaperPresetAndDrawsEveryFigure() {
    QCOMPARE(QString::fromStdString(w_->document().preset().name), QString("paper"));
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QVERIFY2(panel->plot()->graphCount() > 0, panel->figure_id().c_str());
    }
    QVERIFY(w_->rules()->table()->rowCount() > 0);
    QCOMPARE(w_->rules()->verdict_text("corrector.no_oscillation", Channel::kX), QString("pass"));
  }

  // The slower stage measures every prediction on the estimator: the panel shows each quantity
  // with the library's numbers, and the paper's set at 10 ms agrees everywhere it predicts.
  void showsEveryPredictionBesideItsMeasurement() {
    decotune::gui::VerificationPanel* panel = w_->verification();
    QVERIFY(panel->table()->rowCount() > 10);
    const auto& preset = w_->document().preset();
    const decotune::analysis::Verification v = decotune::analysis::verify_channel(
        preset.estimators[Channel::kX], Channel::kX, preset.estimators.discretisation,
        preset.estimators.sample_period_s, preset.tolerances, w_->document().scenario());
    QCOMPARE(panel->table()->rowCount(), static_cast<int>(v.quantities.size()));
    for (const auto& q : v.quantities) {
      const int row = panel->row_of(QString::fromStdString(q.id));
      QVERIFY2(row >= 0, q.id.c_str());
      QCOMPARE(panel->table()->item(row, decotune::gui::VerificationPanel::kMeasured)->text(),
               QString::number(*q.measured, 'g', 4));
      QCOMPARE(panel->table()->item(row, decotune::gui::VerificationPanel::kAgrees)->text(),
               QString("yes"));
    }
    QVERIFY2(panel->summary()->text().startsWith("Every prediction agrees"),
             qPrintable(panel->summary()->text()));
  }

  void typingK2FlipsNoOscillationAndChangesThePlots() {
    const std::vector<double> before = plotted(*w_, "time-response");
    const std::vector<double> bode_before = plotted(*w_, "bode-magnitude");
    auto* k2 = w_->editor()->spin_box(Field::kK2);
    k2->selectAll();
    QTest::keyClicks(k2, "0.5");
    QTest::keyClick(k2, Qt::Key_Return);
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), 0.5);
    SETTLE(*w_);
    // k2^2 >= 4 eps_c^(4 alpha_c) k1 no longer holds for x, and only there.
    QCOMPARE(w_->rules()->verdict_text("corrector.no_oscillation", Channel::kX), QString("FAIL"));
    QCOMPARE(w_->rules()->verdict_text("corrector.no_oscillation", Channel::kY), QString("pass"));
    QCOMPARE(shown_value(*w_, "corrector.no_oscillation", Channel::kX), 0.5);
    QVERIFY(plotted(*w_, "time-response") != before);
    QVERIFY(plotted(*w_, "bode-magnitude") != bode_before);
  }

  void alphaCOfOneFailsItsRangeRule() {
    QCOMPARE(w_->rules()->verdict_text("corrector.range.alpha_c.upper", Channel::kX),
             QString("pass"));
    w_->editor()->spin_box(Field::kAlphaC)->setValue(1.0);
    SETTLE(*w_);
    QCOMPARE(w_->rules()->verdict_text("corrector.range.alpha_c.upper", Channel::kX),
             QString("FAIL"));
    QVERIFY(w_->rules()->summary()->text().contains("error"));
  }

  void activatingARuleEditsItsChannel() {
    QCOMPARE(w_->editor()->channel(), Channel::kX);
    QTableWidget* table = w_->rules()->table();
    const int row = w_->rules()->row_of("observer.no_oscillation", Channel::kTheta);
    QVERIFY(row >= 0);
    table->setFocus();
    table->setCurrentCell(row, decotune::gui::RulePanel::kId);
    QTest::keyClick(table, Qt::Key_Return);
    QCOMPARE(w_->editor()->channel(), Channel::kTheta);
    QCOMPARE(w_->editor()->spin_box(Field::kK4)->value(), k(*w_, Channel::kTheta, Field::kK4));
  }

  void aValueTheEngineRefusesIsNotAppliedAndSaysWhy() {
    const auto before = w_->document().preset();
    const int commands = w_->document().undo_stack().count();
    auto* k1 = w_->editor()->spin_box(Field::kK1);
    k1->setValue(-1.0);
    QLabel* refusal = w_->editor()->refusal_label(Field::kK1);
    QVERIFY(!refusal->isHidden());
    std::string why;
    decotune::CorrectorParams bad = before.estimators[Channel::kX].corrector;
    bad.k1 = -1.0;
    QVERIFY(!bad.is_valid(&why));
    QVERIFY2(refusal->text().contains(QString::fromStdString(why)), qPrintable(refusal->text()));
    QCOMPARE(k1->value(), 1.0);
    QVERIFY(w_->document().preset() == before);
    QCOMPARE(w_->document().undo_stack().count(), commands);
  }

  void fastEditsGiveOneResultForTheLastEdit() {
    const int jobs = w_->controller().jobs_started();
    const int delivered = w_->controller().live_delivered();
    auto* k2 = w_->editor()->spin_box(Field::kK2);
    for (double v : {10.0, 11.0, 12.0, 13.0, 14.0}) k2->setValue(v);
    SETTLE(*w_);
    QCOMPARE(w_->controller().jobs_started() - jobs, 1);
    QCOMPARE(w_->controller().live_delivered() - delivered, 1);
    QCOMPARE(shown_value(*w_, "corrector.no_oscillation", Channel::kX), 14.0);

    // Edits while a job runs: whatever finishes in between, the last edit is what is shown.
    k2->setValue(20.0);
    QTRY_VERIFY_WITH_TIMEOUT(w_->controller().jobs_started() > jobs + 1, kTimeoutMs);
    k2->setValue(21.0);
    k2->setValue(22.0);
    SETTLE(*w_);
    QCOMPARE(shown_value(*w_, "corrector.no_oscillation", Channel::kX), 22.0);
    QVERIFY(w_->controller().jobs_started() - jobs <= 3);
    const std::vector<double> shown = plotted(*w_, "time-response");

    // The same set computed from scratch draws the same curves.
    MainWindow fresh;
    SETTLE(fresh);
    fresh.editor()->spin_box(Field::kK2)->setValue(22.0);
    SETTLE(fresh);
    QVERIFY(plotted(fresh, "time-response") == shown);
  }

  void aNewerEditDropsTheSlowStageOfTheOlderOne() {
    auto* k3 = w_->editor()->spin_box(Field::kK3);
    // Catch the moment between an edit's fast stage and its slow stage (which takes several
    // times longer); an edit then makes that slow stage stale.
    bool caught = false;
    for (int attempt = 0; attempt < 5 && !caught; ++attempt) {
      k3->setValue(10.0 + attempt);
      QTRY_VERIFY_WITH_TIMEOUT(w_->live_drawn(), kTimeoutMs);
      if (w_->extended_drawn()) {
        SETTLE(*w_);
        continue;
      }
      caught = true;
      const int extended = w_->controller().extended_delivered();
      k3->setValue(42.0);
      SETTLE(*w_);
      QCOMPARE(w_->controller().extended_delivered() - extended, 1);
      // k4 >= 2 sqrt(k3) with k3 = 42.
      const int row = w_->rules()->row_of("observer.no_oscillation", Channel::kX);
      QCOMPARE(w_->rules()->table()->item(row, decotune::gui::RulePanel::kThreshold)->text(),
               QString(">= 12.961"));
      QCOMPARE(k(*w_, Channel::kX, Field::kK3), 42.0);
    }
    if (!caught) QSKIP("every slow stage finished before the next poll");
  }

  void closingWhileComputingEndsCleanly() {
    const int jobs = w_->controller().jobs_started();
    w_->editor()->spin_box(Field::kK2)->setValue(3.0);
    QTRY_VERIFY_WITH_TIMEOUT(w_->controller().jobs_started() > jobs, kTimeoutMs);
    QVERIFY(!w_->controller().is_idle());
    w_.reset();  // cancels the slow stage and joins the worker thread
    QVERIFY(!w_);
  }

  void undoAndRedoRestoreValuesAndResults() {
    const std::vector<double> original = plotted(*w_, "time-response");
    w_->editor()->spin_box(Field::kK2)->setValue(0.5);
    SETTLE(*w_);
    const std::vector<double> edited = plotted(*w_, "time-response");
    QVERIFY(edited != original);

    w_->document().undo_stack().undo();
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), 30.0);
    QCOMPARE(w_->editor()->spin_box(Field::kK2)->value(), 30.0);
    SETTLE(*w_);
    QCOMPARE(w_->rules()->verdict_text("corrector.no_oscillation", Channel::kX), QString("pass"));
    QVERIFY(plotted(*w_, "time-response") == original);

    w_->document().undo_stack().redo();
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), 0.5);
    SETTLE(*w_);
    QCOMPARE(w_->rules()->verdict_text("corrector.no_oscillation", Channel::kX), QString("FAIL"));
    QVERIFY(plotted(*w_, "time-response") == edited);
  }

  void aSliderDragIsOneUndoStep() {
    QSlider* slider = w_->editor()->slider(Field::kK1);
    const int commands = w_->document().undo_stack().count();
    const int start = slider->value();
    slider->setSliderDown(true);
    for (int step = 1; step <= 5; ++step) slider->setValue(start + 10 * step);
    slider->setSliderDown(false);
    QCOMPARE(w_->document().undo_stack().count(), commands + 1);
    const double dragged = decotune::gui::ParameterEditor::slider_value(Field::kK1, start + 50);
    QCOMPARE(k(*w_, Channel::kX, Field::kK1), dragged);
    QCOMPARE(w_->editor()->spin_box(Field::kK1)->value(), dragged);
    SETTLE(*w_);
    w_->document().undo_stack().undo();
    QCOMPARE(k(*w_, Channel::kX, Field::kK1), 1.0);
  }

  void allChannelsEditsEverySixAtOnce() {
    w_->editor()->all_channels_box()->setChecked(true);
    w_->editor()->spin_box(Field::kK4)->setValue(9.0);
    for (Channel c : decotune::kAllChannels) QCOMPARE(k(*w_, c, Field::kK4), 9.0);
    QCOMPARE(w_->document().undo_stack().count(), 1);
    SETTLE(*w_);
  }

  void acceptingATuningResultIsOneUndoableEdit() {
    decotune::gui::TuningPanel* panel = w_->tuning();
    QCOMPARE(w_->plots()->tabText(w_->plots()->indexOf(w_->tuning_tab())), QString("Tuning"));
    QVERIFY(w_->tuning_tab()->isAncestorOf(panel));
    // The tab tunes the set as edited, on the scenario the window simulates.
    w_->editor()->spin_box(Field::kK2)->setValue(12.0);
    QVERIFY(w_->select_scenario("step"));
    SETTLE(*w_);
    w_->plots()->setCurrentWidget(w_->tuning_tab());
    panel->max_evaluations_box()->setValue(6);
    panel->training_seeds_box()->setValue(1);
    panel->validation_seeds_box()->setValue(0);
    QSignalSpy finished(panel, &decotune::gui::TuningPanel::finished);
    panel->start_button()->click();
    QTRY_VERIFY_WITH_TIMEOUT(finished.count() == 1, kTimeoutMs);
    QVERIFY(panel->accept_button()->isEnabled());

    const decotune::EstimatorSet before = w_->document().preset().estimators;
    const int commands = w_->document().undo_stack().count();
    panel->accept_button()->click();
    const decotune::tuning::Candidate& tuned = panel->result()->result.tuned;
    QVERIFY(w_->document().preset().estimators == tuned.estimators);
    if (tuned.estimators == before) QSKIP("six evaluations found nothing better than the start");
    QCOMPARE(w_->document().undo_stack().count(), commands + 1);
    QCOMPARE(w_->document().undo_stack().undoText(), QString("Accept the tuned parameters"));
    SETTLE(*w_);
    w_->document().undo_stack().undo();
    QVERIFY(w_->document().preset().estimators == before);
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), 12.0);
  }

  void fileExportOpensTheDialogOnTheCurrentSet() {
    w_->editor()->spin_box(Field::kK1)->setValue(0.0);  // fails corrector.range.k1, an error
    w_->export_action()->trigger();
    decotune::gui::ExportDialog* dialog = nullptr;
    QTRY_VERIFY((dialog = w_->findChild<decotune::gui::ExportDialog*>("export_dialog")) &&
                dialog->isVisible());
    bool names_k1 = false;
    for (const std::string& rule : dialog->failed_rules()) {
      names_k1 = names_k1 || rule.find("corrector.range.k1") != std::string::npos;
    }
    QVERIFY(names_k1);
    dialog->close();
    QTRY_VERIFY(w_->findChild<decotune::gui::ExportDialog*>("export_dialog") == nullptr);
  }

  void saveAndOpenRoundTrip() {
    w_->editor()->spin_box(Field::kK1)->setValue(2.0);
    w_->editor()->spin_box(Field::kAlphaO)->setValue(0.55);
    QVERIFY(w_->isWindowModified());
    const QString path = files_.filePath("edited.yaml");
    QVERIFY(w_->save_preset(path));
    QVERIFY(QFile::exists(path));
    QVERIFY(w_->document().undo_stack().isClean());
    QVERIFY(!w_->isWindowModified());

    MainWindow other;
    SETTLE(other);
    QVERIFY(other.open_preset(path));
    QVERIFY(other.document().preset() == w_->document().preset());
    QCOMPARE(k(other, Channel::kX, Field::kK1), 2.0);
    QCOMPARE(other.document().source(), path);
    SETTLE(other);
    QVERIFY(plotted(other, "time-response") == plotted(*w_, "time-response"));
    QVERIFY(QSettings()
                .value("recent_files")
                .toStringList()
                .contains(QFileInfo(path).absoluteFilePath()));
  }

  void aBuiltInStaysABuiltInBesideAFileOfItsName() {
    const QString cwd = QDir::currentPath();
    QVERIFY(QDir::setCurrent(files_.path()));
    {
      QFile f("paper");
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("not a preset\n");
    }
    QVERIFY(w_->open_preset("paper"));
    const bool is_file = w_->document().source_is_file();
    QVERIFY(QDir::setCurrent(cwd));
    QVERIFY(!is_file);  // Save asks where instead of overwriting ./paper
    QVERIFY(!QSettings().value("recent_files").toStringList().contains(files_.filePath("paper")));
  }

  void compareOverlaysDashedCurvesOnEveryPlot() {
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QCOMPARE(dashed_graphs(*panel->plot()), 0);
    }
    QVERIFY(w_->load_reference("paper"));
    w_->editor()->spin_box(Field::kK2)->setValue(5.0);
    SETTLE(*w_);
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QCustomPlot* plot = panel->plot();
      QVERIFY2(dashed_graphs(*plot) > 0, panel->figure_id().c_str());
      bool tagged = false;
      for (int g = 0; g < plot->graphCount(); ++g) {
        if (plot->graph(g)->pen().style() == Qt::DashLine) {
          tagged = tagged || plot->graph(g)->name().contains("(paper)");
        }
      }
      QVERIFY2(tagged, panel->figure_id().c_str());
    }
    w_->clear_reference();
    SETTLE(*w_);
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QCOMPARE(dashed_graphs(*panel->plot()), 0);
    }
  }

  void currentAsReferenceIsOverlaidAsItWas() {
    w_->set_current_as_reference();
    w_->editor()->spin_box(Field::kK3)->setValue(40.0);
    SETTLE(*w_);
    QVERIFY(dashed_graphs(*w_->plots()->panel("uncertainty")->plot()) > 0);
    QCOMPARE(w_->document().current_tag(), QString("current"));
  }

  void aBadPresetFileShowsTheLoadersMessageAndChangesNothing() {
    const QString path = files_.filePath("bad.yaml");
    {
      QFile f(path);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("name: bad\nestimators:\n  corrector:\n    k11: 1\n");
    }
    QString expected;
    try {
      decotune::presets::load_preset(path.toStdString());
    } catch (const decotune::presets::PresetError& e) {
      expected = QString::fromStdString(e.what());
    }
    QVERIFY(expected.contains("did you mean 'k1'"));
    w_->editor()->spin_box(Field::kK2)->setValue(7.0);
    const auto before = w_->document().preset();
    const QString source = w_->document().source();
    const int commands = w_->document().undo_stack().count();
    QVERIFY(!w_->open_preset(path));
    QCOMPARE(w_->last_error(), expected);
    auto* box = w_->findChild<QMessageBox*>("error_box");
    QVERIFY(box != nullptr);
    QVERIFY(box->isVisible());
    QCOMPARE(box->text(), expected);
    QVERIFY(w_->document().preset() == before);
    QCOMPARE(w_->document().source(), source);
    QCOMPARE(w_->document().undo_stack().count(), commands);
    QCOMPARE(w_->editor()->spin_box(Field::kK2)->value(), 7.0);
  }

  void quadrotorScenariosAreRefusedAndStepIsSimulated() {
    const std::string before = w_->document().scenario().name;
    QVERIFY(!w_->select_scenario("paper-flight"));
    QVERIFY(w_->last_error().contains("open-loop"));
    QCOMPARE(w_->document().scenario().name, before);

    QVERIFY(w_->select_scenario("step"));
    SETTLE(*w_);
    QCOMPARE(QString::fromStdString(w_->document().scenario().name), QString("step"));
    // The step scenario runs 20 s: the time axis of the response ends there.
    QCustomPlot* plot = w_->plots()->panel("time-response")->plot();
    QVERIFY(plot->graphCount() > 0);
    bool found = false;
    const double last = plot->graph(0)->data()->at(plot->graph(0)->dataCount() - 1)->key;
    found = last <= 20.0 + 1e-9 && last > 19.0;
    QVERIFY2(found, qPrintable(QString::number(last)));
  }

  void theAmplitudeSliderMovesTheBodePlots() {
    const std::vector<double> before = plotted(*w_, "bode-magnitude");
    QSlider* slider = w_->plots()->corrector_amplitude_slider();
    slider->setValue(slider->value() - 20);  // one decade lower
    QVERIFY(w_->document().corrector_amplitude() < 0.2);
    SETTLE(*w_);
    QVERIFY(plotted(*w_, "bode-magnitude") != before);
  }

  // Review: opening a preset dropped unsaved edits and their undo history without asking.
  void openingAPresetAsksAboutUnsavedEditsAsClosingDoes() {
    using Answer = MainWindow::UnsavedEdits;
    AnsweringWindow w;
    w.show();
    SETTLE(w);
    QVERIFY(w.open_preset("paper"));  // nothing unsaved: nothing asked
    QVERIFY(w.asked.isEmpty());

    w.editor()->spin_box(Field::kK2)->setValue(7.0);
    const int commands = w.document().undo_stack().count();
    w.answer = Answer::kCancel;
    QVERIFY(!w.open_preset("paper"));
    QCOMPARE(w.asked.size(), 1);
    QVERIFY(w.asked.last().contains("paper"));
    QCOMPARE(k(w, Channel::kX, Field::kK2), 7.0);
    QCOMPARE(w.document().undo_stack().count(), commands);

    // A file that does not load changes nothing and asks nothing.
    const QString bad = files_.filePath("not-a-preset.yaml");
    {
      QFile f(bad);
      QVERIFY(f.open(QIODevice::WriteOnly));
      f.write("name: [\n");
    }
    QVERIFY(!w.open_preset(bad));
    QCOMPARE(w.asked.size(), 1);

    w.answer = Answer::kDiscard;
    QVERIFY(w.open_preset("paper"));
    QCOMPARE(w.asked.size(), 2);
    QCOMPARE(k(w, Channel::kX, Field::kK2), 30.0);
    QCOMPARE(w.document().undo_stack().count(), 0);

    // Save writes the edits to the preset's file before the other one opens.
    const QString path = files_.filePath("asked.yaml");
    QVERIFY(w.save_preset(path));
    w.editor()->spin_box(Field::kK2)->setValue(8.0);
    w.answer = Answer::kSave;
    QVERIFY(w.open_preset("paper"));
    QCOMPARE(w.asked.size(), 3);
    QCOMPARE(
        decotune::presets::load_preset(path.toStdString()).estimators[Channel::kX].corrector.k2,
        8.0);
    QCOMPARE(k(w, Channel::kX, Field::kK2), 30.0);

    // Closing goes through the same question.
    w.editor()->spin_box(Field::kK2)->setValue(9.0);
    w.answer = Answer::kCancel;
    QVERIFY(!w.close());
    QCOMPARE(w.asked.size(), 4);
    QCOMPARE(w.asked.last(), QString("closing"));
    QVERIFY(w.isVisible());
    w.answer = Answer::kDiscard;
    QVERIFY(w.close());
    SETTLE(w);
  }

  // Review: the spin boxes clamped to +-1e12 (k1 = 1e15 became 1e12), Ts to 1000 s, and rounded
  // to 15 decimals (values below 5e-16 showed as 0).
  void aTypedValueIsTakenAsTypedOrRefusedNeverClamped() {
    auto type = [](QWidget* box, const QString& text) {
      box->setFocus();
      QTest::keyClick(box, Qt::Key_A, Qt::ControlModifier);
      QTest::keyClicks(box, text);
      QTest::keyClick(box, Qt::Key_Return);
    };
    auto* k1 = w_->editor()->spin_box(Field::kK1);
    const int commands = w_->document().undo_stack().count();
    type(k1, "1e15");
    QCOMPARE(k(*w_, Channel::kX, Field::kK1), 1e15);
    QCOMPARE(k1->value(), 1e15);
    QCOMPARE(w_->document().undo_stack().count(), commands + 1);

    type(w_->editor()->sample_period_box(), "5000");
    QCOMPARE(w_->document().preset().estimators.sample_period_s, 5000.0);

    auto* k2 = w_->editor()->spin_box(Field::kK2);
    k2->setValue(1e-17);
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), 1e-17);
    QCOMPARE(k2->value(), 1e-17);
    QCOMPARE(k2->text(), QString("1e-17"));

    // More than a double holds: refused with the reason, nothing changes.
    const auto before = w_->document().preset();
    const int count = w_->document().undo_stack().count();
    type(k1, "1e400");
    QLabel* refusal = w_->editor()->refusal_label(Field::kK1);
    QVERIFY(!refusal->isHidden());
    QVERIFY2(refusal->text().contains("1e400"), qPrintable(refusal->text()));
    QVERIFY2(refusal->text().contains("double"), qPrintable(refusal->text()));
    QCOMPARE(k1->value(), 1e15);
    QVERIFY(w_->document().preset() == before);
    QCOMPARE(w_->document().undo_stack().count(), count);
    for (const char* text : {"1e-400", "1e"}) {  // below a double's range; unfinished
      refusal->clear();
      type(k1, text);
      QVERIFY2(refusal->text().contains(QString("k1 = %1 refused").arg(text)),
               qPrintable(refusal->text()));
      QCOMPARE(k1->value(), 1e15);
      QCOMPARE(k1->text(), QString("1e+15"));
    }
    QVERIFY(w_->document().preset() == before);
    QCOMPARE(w_->document().undo_stack().count(), count);

    // Undo takes every edit back.
    while (w_->document().undo_stack().canUndo()) w_->document().undo_stack().undo();
    QCOMPARE(k(*w_, Channel::kX, Field::kK1), 1.0);
    QCOMPARE(k1->value(), 1.0);
    QCOMPARE(w_->editor()->sample_period_box()->value(),
             w_->document().preset().estimators.sample_period_s);
    SETTLE(*w_);
  }

  // Review: moving one amplitude slider re-read the other from its quantised position.
  void movingOneAmplitudeSliderKeepsTheOtherAsSet() {
    w_->document().set_amplitudes(0.37, 0.0123);  // neither on a slider step
    SETTLE(*w_);
    QSlider* corrector = w_->plots()->corrector_amplitude_slider();
    QSlider* observer = w_->plots()->observer_amplitude_slider();
    corrector->setValue(corrector->value() - 3);
    QCOMPARE(w_->document().observer_amplitude(), 0.0123);
    QCOMPARE(w_->document().corrector_amplitude(),
             decotune::gui::PlotArea::amplitude_value(corrector->value()));

    w_->document().set_amplitudes(0.37, 0.0123);
    observer->setValue(observer->value() + 2);
    QCOMPARE(w_->document().corrector_amplitude(), 0.37);
    QCOMPARE(w_->document().observer_amplitude(),
             decotune::gui::PlotArea::amplitude_value(observer->value()));
    SETTLE(*w_);
  }

  // Review: a set that could not be computed left the previous set's curves on every plot.
  void aSetThatCannotBeComputedShowsNoStaleCurves() {
    QVERIFY(w_->load_reference("paper"));
    SETTLE(*w_);
    QSignalSpy failed(w_.get(), &MainWindow::computation_failed);
    w_->editor()->spin_box(Field::kK1)->setValue(0.0);  // valid, but the model is undefined
    QTRY_VERIFY_WITH_TIMEOUT(failed.count() >= 1 && w_->controller().is_idle(), kTimeoutMs);
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QVERIFY2(panel->plot()->graphCount() == 0, panel->figure_id().c_str());
    }
    auto* status = w_->findChild<QLabel*>("compute_status");
    QVERIFY(status->text().startsWith("Cannot compute"));

    w_->document().undo_stack().undo();
    SETTLE(*w_);
    for (decotune::gui::PlotPanel* panel : w_->plots()->panels()) {
      QVERIFY2(dashed_graphs(*panel->plot()) > 0, panel->figure_id().c_str());
    }
  }

  // Review: every edit restarted the debounce, so a continuous drag computed nothing until it
  // stopped.
  void aContinuousDragRecomputesWhileItGoesOn() {
    w_->controller().set_debounce_ms(100);  // much longer than the gaps between the edits
    const std::vector<double> before = plotted(*w_, "time-response");
    const int jobs = w_->controller().jobs_started();
    const int delivered = w_->controller().live_delivered();
    QSlider* slider = w_->editor()->slider(Field::kK2);
    const int start = slider->value();
    const int commands = w_->document().undo_stack().count();
    slider->setSliderDown(true);
    QElapsedTimer stream;
    stream.start();
    int step = 0;
    // A drag that goes on until something has been drawn, or gives up after a minute.
    while (w_->controller().live_delivered() == delivered && stream.elapsed() < 60000) {
      ++step;
      slider->setValue(start - 1 - (step % 40));
      QTest::qWait(10);
    }
    const int jobs_during = w_->controller().jobs_started() - jobs;
    const int drawn_during = w_->controller().live_delivered() - delivered;
    const std::vector<double> during = plotted(*w_, "time-response");
    slider->setSliderDown(false);
    QVERIFY2(jobs_during >= 1, qPrintable(QString("%1 edits").arg(step)));
    QVERIFY(drawn_during >= 1);
    QVERIFY(during != before);
    SETTLE(*w_);
    QCOMPARE(w_->document().undo_stack().count(), commands + 1);
    const double last = decotune::gui::ParameterEditor::slider_value(Field::kK2, slider->value());
    QCOMPARE(k(*w_, Channel::kX, Field::kK2), last);
    QCOMPARE(shown_value(*w_, "corrector.no_oscillation", Channel::kX), last);
  }
};

QTEST_MAIN(MainWindowTest)
#include "main_window_test.moc"
