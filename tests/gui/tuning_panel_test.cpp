// The Tuning tab (app/gui/tuning_panel.hpp): it is configured from the preset's tuning section,
// a short run advances the progress bar and the plots and Accept gives what tuning::tune gives,
// Cancel stops a long run with the best set so far, invalid configurations are refused with the
// reason, and the panel can be destroyed while a run is under way.
#include "tuning_panel.hpp"

#include <qcustomplot.h>

#include <QElapsedTimer>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalSpy>
#include <QTableWidget>
#include <QtTest>
#include <optional>
#include <string>
#include <variant>

#include "decotune/presets/presets.hpp"
#include "decotune/tuning/tune.hpp"
#include "main_window.hpp"
#include "parameter_fields.hpp"
#include "plot_area.hpp"
#include "tune_job.hpp"

using decotune::gui::TuningPanel;
namespace presets = decotune::presets;
namespace tuning = decotune::tuning;

namespace {

/// The paper preset with a small budget: `evaluations` per search over `seeds` training seeds
/// and one validation seed.
presets::Preset paper_with_budget(int evaluations, int seeds) {
  presets::Preset p = presets::load_preset("paper");
  p.tuning.max_evaluations = evaluations;
  p.tuning.training_seeds = seeds;
  p.tuning.validation_seeds = 1;
  return p;
}

/// gps-large-error cut to 20 s (metrics over 10-20 s).
presets::Scenario short_gps() {
  auto s = std::get<decotune::DoubleIntegratorScenario>(presets::load_scenario("gps-large-error"));
  s.duration_s = 20.0;
  return s;
}

constexpr int kRunTimeoutMs = 120'000;  // generous: two shared cores, a debug build

}  // namespace

class TuningPanelTest : public QObject {
  Q_OBJECT

 private slots:
  void editorsShowThePresetsTuningSection() {
    TuningPanel panel;
    presets::Preset p = paper_with_budget(20, 2);
    p.tuning.parameters[0] = {tuning::Quantity::kK1, decotune::Channel::kY, 0.5, 50.0, false};
    p.tuning.objective.weights.velocity_rms = 0.25;
    p.tuning.algorithm = tuning::Algorithm::kCobyla;
    p.tuning.base_seed = 12345678901234ULL;
    panel.set_problem(p, short_gps());
    QCOMPARE(panel.parameter_table()->rowCount(), static_cast<int>(p.tuning.parameters.size()));
    QCOMPARE(panel.weight_edit("velocity_rms")->text(), QString("0.25"));
    std::string why;
    const std::optional<tuning::TuningSpec> spec = panel.configured_spec(&why);
    QVERIFY2(spec.has_value(), why.c_str());
    QVERIFY(*spec == p.tuning);  // every field round-trips through the editors
    QVERIFY(panel.message_label()->text().isEmpty());
    QVERIFY(panel.start_button()->isEnabled());
    QVERIFY(!panel.cancel_button()->isEnabled());
    QVERIFY(!panel.accept_button()->isEnabled());
  }

  void aShortRunAdvancesTheProgressAndAcceptGivesTheTunedSet() {
    TuningPanel panel;
    const presets::Preset p = paper_with_budget(20, 2);
    const presets::Scenario scenario = short_gps();
    panel.set_problem(p, scenario);
    QSignalSpy progress(panel.progress_bar(), &QProgressBar::valueChanged);
    QSignalSpy finished(&panel, &TuningPanel::finished);

    panel.start_button()->click();
    QVERIFY(panel.is_running());
    QVERIFY(!panel.start_button()->isEnabled());
    QVERIFY(panel.cancel_button()->isEnabled());
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    QVERIFY(!panel.is_running());
    QVERIFY2(panel.message_label()->text().isEmpty(), qPrintable(panel.message_label()->text()));
    QVERIFY(progress.count() > 0);
    QVERIFY(panel.progress_bar()->value() > 0);
    QCOMPARE(panel.progress_bar()->maximum(), 20);

    const decotune::cli::TuneJobResult* r = panel.result();
    QVERIFY(r != nullptr);
    const tuning::TuneResult& result = r->result;
    // The plots: one cost history per search, with the searches' numbers; a trace per free
    // parameter over every evaluation of the run.
    QCOMPARE(panel.cost_plot()->graphCount(), static_cast<int>(result.sub_problems.size()));
    for (int i = 0; i < panel.cost_plot()->graphCount(); ++i) {
      const auto& history = result.sub_problems[static_cast<std::size_t>(i)].summary.history;
      QCOMPARE(panel.cost_plot()->graph(i)->dataCount(), static_cast<int>(history.size()));
      QCOMPARE(panel.cost_plot()->graph(i)->data()->at(0)->value, history.front());
    }
    QCOMPARE(panel.parameter_plot()->graphCount(), static_cast<int>(p.tuning.parameters.size()));
    for (int i = 0; i < panel.parameter_plot()->graphCount(); ++i) {
      QCOMPARE(panel.parameter_plot()->graph(i)->dataCount(), result.evaluations);
    }

    // The same spec run by tuning::tune directly gives the same tuned set.
    const tuning::TuneResult direct =
        tuning::tune(scenario, {p.estimators, p.control}, p.tolerances, p.tuning, {.threads = 1});
    QVERIFY(direct.tuned == result.tuned);
    QCOMPARE(result.evaluations, direct.evaluations);

    // Before and after, training and validation, as the run computed them.
    QCOMPARE(panel.results_table()->item(0, 0)->text(),
             QString::number(direct.initial_cost, 'g', 6));
    QCOMPARE(panel.results_table()->item(0, 1)->text(), QString::number(direct.final_cost, 'g', 6));
    QCOMPARE(panel.results_table()->item(1, 1)->text(),
             QString::number(direct.final_validation_cost, 'g', 6));
    QVERIFY(panel.verdict_label()->text().contains("Constraints after"));

    std::optional<decotune::gui::ParameterValues> accepted, reverted;
    connect(&panel, &TuningPanel::accept_requested, this,
            [&](const decotune::gui::ParameterValues& tuned) { accepted = tuned; });
    connect(&panel, &TuningPanel::revert_requested, this,
            [&](const decotune::gui::ParameterValues& start) { reverted = start; });
    QVERIFY(panel.accept_button()->isEnabled());
    panel.accept_button()->click();
    QVERIFY(accepted.has_value());
    const presets::Preset tuned = accepted->applied_to(p);
    QVERIFY(tuned.estimators == direct.tuned.estimators);
    QVERIFY(!(tuned.estimators == p.estimators));
    QVERIFY(tuned.control == direct.tuned.control);
    panel.revert_button()->click();
    QVERIFY(reverted.has_value());
    QVERIFY(reverted->applied_to(tuned) == p);
    QVERIFY(panel.start_button()->isEnabled());
  }

  void cancelStopsALongRunWithTheBestSetSoFar() {
    TuningPanel panel;
    panel.set_problem(paper_with_budget(100'000, 2), short_gps());
    QSignalSpy finished(&panel, &TuningPanel::finished);
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(panel.progress_bar()->value() >= 3, kRunTimeoutMs);
    panel.cancel_button()->click();
    QVERIFY(!panel.cancel_button()->isEnabled());
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    QVERIFY(!panel.is_running());
    QVERIFY(panel.start_button()->isEnabled());

    const decotune::cli::TuneJobResult* r = panel.result();
    QVERIFY(r != nullptr);
    QVERIFY(r->stopped);
    QCOMPARE(r->result.termination, tuning::Termination::kStopped);
    QCOMPARE(r->result.sub_problems.size(), std::size_t{1});  // the observer's never started
    QVERIFY(r->result.evaluations < 100'000);
    QVERIFY(std::isfinite(r->result.final_cost));
    QVERIFY(panel.status_label()->text().contains("stopped"));
    QVERIFY(panel.accept_button()->isEnabled());  // the best set so far can be accepted
  }

  void invalidConfigurationsAreRefusedWithTheReason() {
    TuningPanel panel;
    panel.set_problem(paper_with_budget(20, 2), short_gps());
    QTableWidget* table = panel.parameter_table();

    // lower >= upper: TuningSpec::is_valid's reason.
    table->item(0, TuningPanel::kLowerColumn)->setText("2000");
    QVERIFY2(panel.message_label()->text().contains("parameters[0].upper must be > lower"),
             qPrintable(panel.message_label()->text()));
    QVERIFY(!panel.start_button()->isEnabled());
    panel.start();
    QVERIFY(!panel.is_running());
    QVERIFY(panel.result() == nullptr);

    // Not a number.
    table->item(0, TuningPanel::kLowerColumn)->setText("small");
    QVERIFY2(panel.message_label()->text().contains("parameters[0].lower: expected a number"),
             qPrintable(panel.message_label()->text()));
    table->item(0, TuningPanel::kLowerColumn)->setText("0.01");
    QVERIFY(panel.message_label()->text().isEmpty());
    QVERIFY(panel.start_button()->isEnabled());

    // All weights zero.
    for (const char* w : {"position_rms", "uncertainty_rms"}) panel.weight_edit(w)->setText("0");
    QVERIFY(panel.message_label()->text().contains("at least one weight"));
    panel.weight_edit("position_rms")->setText("1");
    QVERIFY(panel.message_label()->text().isEmpty());

    // Valid as a spec, but the tuning refuses it: a control gain on an open-loop scenario.
    panel.add_parameter_button()->click();
    const int row = table->rowCount() - 1;
    auto* quantity = qobject_cast<QComboBox*>(table->cellWidget(row, TuningPanel::kQuantityColumn));
    QVERIFY(quantity != nullptr);
    quantity->setCurrentText("kp1");
    QVERIFY(panel.message_label()->text().isEmpty());
    QSignalSpy finished(&panel, &TuningPanel::finished);
    panel.start();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    QVERIFY2(panel.message_label()->text().contains("control gain"),
             qPrintable(panel.message_label()->text()));
    QVERIFY(panel.result() == nullptr);
    QVERIFY(panel.start_button()->isEnabled());
  }

  void destroyingThePanelDuringARunEndsTheRun() {
    auto* panel = new TuningPanel;
    panel->set_problem(paper_with_budget(100'000, 2), short_gps());
    panel->start();
    QTRY_VERIFY_WITH_TIMEOUT(panel->progress_bar()->value() >= 1, kRunTimeoutMs);
    QVERIFY(panel->is_running());
    delete panel;  // cancels, waits for the worker; its queued progress is dropped
    QCoreApplication::processEvents();

    // A new problem on a fresh panel runs as usual afterwards.
    TuningPanel again;
    again.set_problem(paper_with_budget(5, 1), short_gps());
    QSignalSpy finished(&again, &TuningPanel::finished);
    again.start();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    QVERIFY(again.result() != nullptr);
  }

  void closingDuringARunDoesNotWaitForTheBeforeAfterEvaluations() {
    // Many validation seeds and one training seed: the before/after evaluations a cancelled run
    // still makes include two on the 200 validation seeds, while an abandoned run ends after the
    // evaluation under way, on one training seed. The yardstick is one validation evaluation.
    presets::Preset p = paper_with_budget(100'000, 1);
    p.tuning.validation_seeds = 200;
    const presets::Scenario scenario = short_gps();
    qint64 validation_ms = 0;
    {
      const tuning::Evaluator evaluator(scenario, {p.estimators, p.control}, p.tolerances, p.tuning,
                                        0);
      QElapsedTimer clock;
      clock.start();
      (void)evaluator.evaluate({p.estimators, p.control}, tuning::SeedRole::kValidation,
                               tuning::Part::kAll);
      validation_ms = clock.elapsed();
    }
    auto* panel = new TuningPanel;
    panel->set_problem(p, scenario);
    panel->start();
    QTRY_VERIFY_WITH_TIMEOUT(panel->progress_bar()->value() >= 1, kRunTimeoutMs);
    QElapsedTimer clock;
    clock.start();
    delete panel;
    const qint64 close_ms = clock.elapsed();
    QVERIFY2(close_ms < validation_ms / 2,
             qPrintable(QString("closing took %1 ms, one validation evaluation %2 ms")
                            .arg(close_ms)
                            .arg(validation_ms)));
    QCoreApplication::processEvents();
  }

  // Review: Accept replaced the whole set with the snapshot taken at Start, so an edit made
  // during the run was lost; Revert put back the whole start set.
  void acceptAndRevertChangeOnlyTheRunsFreeParametersInTheWindowsSet() {
    decotune::gui::MainWindow w;
    presets::Preset p = paper_with_budget(100'000, 2);
    p.scenario = std::get<decotune::DoubleIntegratorScenario>(short_gps());
    // Channel x's own k1 and a tied k3 (the scenario runs channel x).
    using decotune::Channel;
    p.tuning.parameters = {{tuning::Quantity::kK1, Channel::kX, 0.01, 1000.0, true},
                           {tuning::Quantity::kK3, std::nullopt, 0.01, 1000.0, true}};
    p.estimators[Channel::kY].observer.k3 = 3.0;  // the tied k3 differs between channels
    w.document().set_preset(p, "paper");
    TuningPanel* panel = w.tuning();
    QSignalSpy finished(panel, &TuningPanel::finished);
    panel->start();
    QTRY_VERIFY_WITH_TIMEOUT(panel->progress_bar()->value() >= 5, kRunTimeoutMs);
    // During the run: channel y's k1, which the run does not tune.
    QVERIFY(!w.document().edit(Channel::kY, decotune::gui::Field::kK1, 4.25));
    panel->cancel();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    const decotune::cli::TuneJobResult* r = panel->result();
    QVERIFY(r != nullptr);
    const decotune::EstimatorSet tuned = r->result.tuned.estimators;

    const int steps = w.document().undo_stack().count();
    panel->accept_button()->click();
    QCOMPARE(w.document().undo_stack().count(), steps + 1);  // one undoable edit
    const decotune::EstimatorSet& accepted = w.document().preset().estimators;
    QCOMPARE(accepted[Channel::kY].corrector.k1, 4.25);  // the edit made during the run stays
    QCOMPARE(accepted[Channel::kX].corrector.k1, tuned[Channel::kX].corrector.k1);
    for (Channel c : decotune::kAllChannels) {
      QCOMPARE(accepted[c].observer.k3, tuned[Channel::kX].observer.k3);  // tied: all six
      QCOMPARE(accepted[c].corrector.k2, p.estimators[c].corrector.k2);   // not free: as it was
    }

    // Revert: the free parameters as each channel had them at Start; the later edit stays.
    panel->revert_button()->click();
    QCOMPARE(w.document().undo_stack().count(), steps + 2);
    presets::Preset expected = p;
    expected.estimators[Channel::kY].corrector.k1 = 4.25;
    QVERIFY(w.document().preset() == expected);
    w.document().undo_stack().undo();
    QVERIFY(w.document().preset().estimators == accepted);
  }

  // Review: after Accept, showing a plot tab and coming back dropped the result and disabled
  // Revert, because every parameter change (Accept's own too) reloaded the tab's problem.
  void aFinishedResultSurvivesParameterEditsUntilTheProblemChanges() {
    decotune::gui::MainWindow w;
    presets::Preset p = paper_with_budget(20, 2);
    p.scenario = std::get<decotune::DoubleIntegratorScenario>(short_gps());
    w.document().set_preset(p, "paper");
    TuningPanel* panel = w.tuning();
    w.plots()->setCurrentWidget(w.tuning_tab());
    panel->max_evaluations_box()->setValue(15);  // an editor change of the user's
    QSignalSpy finished(panel, &TuningPanel::finished);
    panel->start();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    const decotune::cli::TuneJobResult* r = panel->result();
    QVERIFY(r != nullptr);

    panel->accept_button()->click();
    const presets::Preset accepted = w.document().preset();
    QVERIFY(accepted.estimators == r->result.tuned.estimators);
    w.plots()->setCurrentIndex(0);
    w.plots()->setCurrentWidget(w.tuning_tab());
    QCOMPARE(panel->result(), r);  // still shown, with its table
    QVERIFY(panel->results_table()->rowCount() > 0);
    QVERIFY(panel->accept_button()->isEnabled());
    QVERIFY(panel->revert_button()->isEnabled());
    QCOMPARE(panel->max_evaluations_box()->value(), 15);  // the editors are not reloaded

    // An edit in the window: still the same result; the next run starts from the edited set.
    QVERIFY(!w.document().edit(decotune::Channel::kX, decotune::gui::Field::kK2, 33.0));
    QCOMPARE(panel->result(), r);
    QVERIFY(panel->revert_button()->isEnabled());
    panel->start();
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 2, kRunTimeoutMs);
    QVERIFY(panel->result() != nullptr);
    QCOMPARE(panel->result()->result.initial.estimators[decotune::Channel::kX].corrector.k2, 33.0);
    QCOMPARE(panel->result()->result.evaluations <= 2 * 15, true);

    // A real change of the problem (another scenario) drops the result.
    QVERIFY(w.select_scenario("step"));
    QVERIFY(panel->result() == nullptr);
    QVERIFY(!panel->revert_button()->isEnabled());
    QCOMPARE(panel->max_evaluations_box()->value(), 20);  // the preset's section again
  }

  void aNewProblemDuringARunDropsTheRun() {
    TuningPanel panel;
    panel.set_problem(paper_with_budget(100'000, 2), short_gps());
    QSignalSpy finished(&panel, &TuningPanel::finished);
    panel.start();
    QTRY_VERIFY_WITH_TIMEOUT(panel.progress_bar()->value() >= 1, kRunTimeoutMs);
    presets::Preset other = paper_with_budget(5, 1);
    other.name = "other";
    panel.set_problem(other, short_gps());
    QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, kRunTimeoutMs);
    QVERIFY(panel.result() == nullptr);  // the dropped run's result is not shown
    QCOMPARE(panel.max_evaluations_box()->value(), 5);
    QVERIFY(panel.start_button()->isEnabled());
  }
};

QTEST_MAIN(TuningPanelTest)
#include "tuning_panel_test.moc"
