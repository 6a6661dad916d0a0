#include "main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QStatusBar>
#include <QToolBar>
#include <QUndoStack>
#include <utility>

#include "export_dialog.hpp"
#include "parameter_editor.hpp"
#include "plot_area.hpp"
#include "recent_files.hpp"
#include "rule_panel.hpp"
#include "verification_panel.hpp"
#include "tuning_panel.hpp"

namespace decotune::gui {
namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }
const QString kPresetFilter = QObject::tr("Presets (*.yaml *.yml);;All files (*)");

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
  setObjectName("main_window");
  plots_ = new PlotArea;
  setCentralWidget(plots_);
  tuning_ = new TuningPanel;
  tuning_->setObjectName("tuning_panel");
  // Scrolled, so that the panel's many editors do not make the whole window taller.
  tuning_tab_ = new QScrollArea;
  tuning_tab_->setObjectName("tuning_tab");
  tuning_tab_->setWidget(tuning_);
  tuning_tab_->setWidgetResizable(true);
  tuning_tab_->setFrameShape(QFrame::NoFrame);
  plots_->addTab(tuning_tab_, tr("Tuning"));

  editor_ = new ParameterEditor;
  auto* scroll = new QScrollArea;
  scroll->setWidget(editor_);
  scroll->setWidgetResizable(true);
  scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  scroll->setMinimumWidth(editor_->sizeHint().width() + 20);
  auto* left = new QDockWidget(tr("Parameters"));
  left->setObjectName("parameters_dock");
  left->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  left->setWidget(scroll);
  addDockWidget(Qt::LeftDockWidgetArea, left);

  rules_ = new RulePanel;
  auto* bottom = new QDockWidget(tr("Rules (decotune check)"));
  bottom->setObjectName("rules_dock");
  bottom->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  bottom->setWidget(rules_);
  addDockWidget(Qt::BottomDockWidgetArea, bottom);
  verification_ = new VerificationPanel;
  auto* measured = new QDockWidget(tr("Predicted against measured"));
  measured->setObjectName("verification_dock");
  measured->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
  measured->setWidget(verification_);
  addDockWidget(Qt::BottomDockWidgetArea, measured);
  tabifyDockWidget(bottom, measured);
  bottom->raise();
  resizeDocks({bottom}, {220}, Qt::Vertical);

  status_ = new QLabel;
  status_->setObjectName("compute_status");
  compare_label_ = new QLabel;
  statusBar()->addWidget(status_, 1);
  statusBar()->addPermanentWidget(compare_label_);

  build_menus();
  wire();
  const auto failed = document_.open("paper");
  if (failed) show_error(tr("Cannot open the built-in preset"), *failed);
  resize(1280, 800);
}

MainWindow::~MainWindow() = default;

void MainWindow::build_menus() {
  QMenu* file = menuBar()->addMenu(tr("&File"));
  QAction* open = file->addAction(tr("&Open preset..."), this, &MainWindow::open_dialog);
  open->setShortcut(QKeySequence::Open);
  QMenu* builtins = file->addMenu(tr("Open &built-in preset"));
  for (const std::string& name : presets::builtin_preset_names()) {
    builtins->addAction(q(name), this, [this, name] { open_preset(q(name)); });
  }
  QMenu* recent_menu = file->addMenu(tr("Open &recent"));
  recent_ = new RecentFiles(recent_menu, this);
  connect(recent_, &RecentFiles::open_requested, this, &MainWindow::open_preset);
  file->addSeparator();
  file->addAction(tr("&Save"), this, &MainWindow::save)->setShortcut(QKeySequence::Save);
  file->addAction(tr("Save &as..."), this, &MainWindow::save_as_dialog)
      ->setShortcut(QKeySequence::SaveAs);
  file->addSeparator();
  export_action_ =
      file->addAction(tr("&Export for firmware..."), this, &MainWindow::open_export_dialog);
  export_action_->setShortcut(tr("Ctrl+E"));
  file->addSeparator();
  file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

  QMenu* edit = menuBar()->addMenu(tr("&Edit"));
  QAction* undo = document_.undo_stack().createUndoAction(this, tr("&Undo"));
  undo->setShortcut(QKeySequence::Undo);
  QAction* redo = document_.undo_stack().createRedoAction(this, tr("&Redo"));
  redo->setShortcut(QKeySequence::Redo);
  edit->addAction(undo);
  edit->addAction(redo);

  QMenu* scenario = menuBar()->addMenu(tr("&Scenario"));
  scenario->addAction(tr("The preset's own"), this, [this] { select_scenario(""); });
  for (const char* name : {"step", "gps-large-error"}) {
    scenario->addAction(name, this, [this, name] { select_scenario(name); });
  }
  scenario->addAction(tr("From &file..."), this, &MainWindow::scenario_file_dialog);

  QMenu* compare = menuBar()->addMenu(tr("&Compare"));
  compare->addAction(tr("Compare with a preset &file..."), this,
                     &MainWindow::reference_file_dialog);
  for (const std::string& name : presets::builtin_preset_names()) {
    compare->addAction(tr("Compare with built-in '%1'").arg(q(name)), this,
                       [this, name] { load_reference(q(name)); });
  }
  compare->addAction(tr("Set current as &reference"), this, &MainWindow::set_current_as_reference);
  compare->addAction(tr("&Clear the reference"), this, &MainWindow::clear_reference);

  QToolBar* bar = addToolBar(tr("Workbench"));
  bar->setObjectName("workbench_toolbar");
  bar->setMovable(false);
  bar->addAction(undo);
  bar->addAction(redo);
  bar->addSeparator();
  bar->addWidget(new QLabel(tr(" Scenario: ")));
  scenario_box_ = new QComboBox;
  scenario_box_->setObjectName("scenario_box");
  scenario_box_->setMinimumContentsLength(18);
  scenario_box_->setSizeAdjustPolicy(QComboBox::AdjustToContents);
  bar->addWidget(scenario_box_);
  connect(scenario_box_, &QComboBox::activated, this, [this](int index) {
    const QString choice = scenario_box_->itemData(index).toString();
    if (choice == "<file>") {
      scenario_file_dialog();
    } else {
      select_scenario(choice);
    }
    update_scenario_box();
  });
  bar->addSeparator();
  bar->addAction(tr("Set current as reference"), this, &MainWindow::set_current_as_reference);
  bar->addAction(tr("Clear reference"), this, &MainWindow::clear_reference);
}

void MainWindow::wire() {
  connect(editor_, &ParameterEditor::edit_requested, this,
          [this](Channel c, Field f, double v, bool all, int drag) {
            if (auto why = document_.edit(c, f, v, all, drag)) show_error(tr("Refused"), *why);
          });
  connect(editor_, &ParameterEditor::sample_period_requested, this, [this](double ts) {
    if (auto why = document_.set_sample_period(ts)) show_error(tr("Refused"), *why);
  });
  connect(editor_, &ParameterEditor::discretisation_requested, &document_,
          &Document::set_discretisation);
  connect(plots_, &PlotArea::amplitudes_requested, &document_, &Document::set_amplitudes);
  connect(rules_, &RulePanel::channel_activated, editor_, &ParameterEditor::set_channel);

  connect(&document_, &Document::parameters_changed, this, [this] {
    editor_->set_estimators(document_.preset().estimators);
    refresh_tuning_problem();
    recompute();
  });
  connect(&document_, &Document::preset_replaced, this, [this] {
    editor_->set_estimators(document_.preset().estimators);
    update_title();
    recompute();
  });
  connect(&document_, &Document::scenario_changed, this, [this] {
    editor_->set_simulated_channel(document_.scenario().channel);
    editor_->set_channel(document_.scenario().channel);
    update_scenario_box();
    plots_->set_amplitudes(document_.corrector_amplitude(), document_.observer_amplitude(),
                           document_.scenario().channel);
    // A new preset or scenario is a new problem: a run under way for the old one is dropped.
    tuning_->set_problem(document_.preset(), presets::Scenario{document_.scenario()});
    recompute();
  });
  // Accept and Revert change the run's free parameters in the set as it is now, one undo step.
  connect(tuning_, &TuningPanel::accept_requested, this, [this](const ParameterValues& tuned) {
    document_.apply_parameters(tuned.applied_to(document_.preset()),
                               tr("Accept the tuned parameters"));
  });
  connect(tuning_, &TuningPanel::revert_requested, this, [this](const ParameterValues& start) {
    document_.apply_parameters(start.applied_to(document_.preset()),
                               tr("Revert to the parameters before tuning"));
  });
  connect(&document_, &Document::amplitudes_changed, this, [this] {
    plots_->set_amplitudes(document_.corrector_amplitude(), document_.observer_amplitude(),
                           document_.scenario().channel);
    recompute();
  });
  connect(&document_, &Document::reference_changed, this, [this] {
    update_compare_label();
    recompute();
  });
  connect(&document_, &Document::source_changed, this, &MainWindow::update_title);

  connect(&controller_, &LiveController::live_ready, this, &MainWindow::on_live);
  connect(&controller_, &LiveController::extended_ready, this, &MainWindow::on_extended);
  connect(&controller_, &LiveController::failed, this, &MainWindow::on_failed);
  connect(&controller_, &LiveController::busy_changed, this, [this](bool busy) {
    if (busy) status_->setText(tr("Computing..."));
  });
}

void MainWindow::recompute() {
  live_drawn_ = false;
  extended_drawn_ = false;
  controller_.submit(document_.request(), document_.reference_request());
}

void MainWindow::on_live(const LiveUpdate& update) {
  // An earlier edit's result while newer ones wait (a drag): drawn, but not called the latest.
  const bool latest = controller_.is_latest(update.generation);
  plots_->set_tags(document_.current_tag(), document_.reference_tag());
  plots_->show_live(update);
  rules_->show_report(update.live->check);
  QString text = tr("Simulated %1 (channel %2) in %3 ms; describing function and chatter...")
                     .arg(q(update.request.scenario.name))
                     .arg(q(std::string(to_string(update.request.scenario.channel))))
                     .arg(update.seconds * 1e3, 0, 'f', 0);
  if (update.live->simulation.status != SimulationStatus::kCompleted) {
    text += tr(" The simulation diverged.");
  }
  if (!update.reference_error.isEmpty()) {
    text += tr(" The reference could not be computed: %1").arg(update.reference_error);
  }
  if (!latest) text = tr("An earlier edit: ") + text + tr(" The latest edit is being computed.");
  status_->setText(text);
  if (!latest) return;
  live_drawn_ = true;
  emit results_drawn(false);
}

void MainWindow::on_extended(const ExtendedUpdate& update) {
  plots_->show_extended(update);
  if (update.extended) verification_->show_verification(update.extended->verification);
  QString text = status_->text();
  text.replace(tr("describing function and chatter..."),
               tr("describing function and chatter in %1 ms").arg(update.seconds * 1e3, 0, 'f', 0));
  status_->setText(text);
  extended_drawn_ = true;
  emit results_drawn(true);
}

void MainWindow::on_failed(const FailedUpdate& update) {
  // Nothing of an earlier set stays on show as if it were this one's.
  plots_->show_not_computed(update.message, update.extended_only);
  if (update.check) rules_->show_report(*update.check, true);
  verification_->clear(tr("Not measured: %1").arg(update.message));
  status_->setText(
      update.extended_only
          ? tr("Cannot compute the describing function and chatter: %1").arg(update.message)
          : tr("Cannot compute: %1").arg(update.message));
  emit computation_failed(update.message);
}

void MainWindow::refresh_tuning_problem() {
  // The same problem with other parameters: the panel keeps its editors, run and result.
  tuning_->set_problem(document_.preset(), presets::Scenario{document_.scenario()});
}

void MainWindow::open_export_dialog() {
  auto* dialog = new ExportDialog(document_.preset(), document_.source(), this);
  dialog->setObjectName("export_dialog");
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  dialog->open();
}

void MainWindow::show_error(const QString& title, const QString& message) {
  last_error_ = message;
  statusBar()->showMessage(message, 10000);
  if (error_box_ == nullptr) {
    error_box_ = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, this);
    error_box_->setObjectName("error_box");
  }
  error_box_->setWindowTitle(title);
  error_box_->setText(message);
  error_box_->open();
}

bool MainWindow::open_preset(const QString& name_or_path) {
  // Loaded first: a file that does not load changes nothing, and asks nothing.
  presets::Preset loaded;
  if (auto why = Document::load(name_or_path, &loaded)) {
    show_error(tr("Cannot open the preset"), *why);
    return false;
  }
  if (!settle_unsaved_edits(tr("opening '%1'").arg(name_or_path))) return false;
  document_.set_preset(std::move(loaded), name_or_path);
  if (document_.source_is_file()) recent_->add(name_or_path);
  if (!document_.scenario_notice().isEmpty()) {
    statusBar()->showMessage(document_.scenario_notice(), 10000);
  }
  return true;
}

bool MainWindow::save_preset(const QString& path) {
  if (auto why = document_.save(path)) {
    show_error(tr("Cannot save the preset"), *why);
    return false;
  }
  recent_->add(path);
  statusBar()->showMessage(tr("Saved %1").arg(path), 5000);
  return true;
}

bool MainWindow::select_scenario(const QString& name_or_path) {
  if (auto why = document_.select_scenario(name_or_path)) {
    show_error(tr("Cannot use the scenario"), *why);
    update_scenario_box();
    return false;
  }
  return true;
}

bool MainWindow::load_reference(const QString& name_or_path) {
  if (auto why = document_.load_reference(name_or_path)) {
    show_error(tr("Cannot open the reference preset"), *why);
    return false;
  }
  return true;
}

void MainWindow::set_current_as_reference() {
  const presets::Preset& p = document_.preset();
  document_.set_reference(p, p.name.empty() ? tr("reference") : q(p.name));
}

void MainWindow::clear_reference() { document_.clear_reference(); }

void MainWindow::update_title() {
  const presets::Preset& p = document_.preset();
  setWindowTitle(tr("decotune workbench - %1 (%2)[*]")
                     .arg(p.name.empty() ? tr("unnamed") : q(p.name), document_.source()));
  setWindowModified(!document_.undo_stack().isClean());
}

void MainWindow::update_scenario_box() {
  const QSignalBlocker block(scenario_box_);
  scenario_box_->clear();
  const presets::Preset& p = document_.preset();
  scenario_box_->addItem(tr("preset's own (%1)").arg(q(presets::scenario_name(p.scenario))), "");
  scenario_box_->addItem("step", "step");
  scenario_box_->addItem("gps-large-error", "gps-large-error");
  const QString choice = document_.scenario_choice();
  int index = scenario_box_->findData(choice);
  if (index < 0) {
    scenario_box_->addItem(QFileInfo(choice).fileName(), choice);
    index = scenario_box_->count() - 1;
  }
  scenario_box_->addItem(tr("scenario file..."), "<file>");
  scenario_box_->setCurrentIndex(index);
}

void MainWindow::update_compare_label() {
  compare_label_->setText(document_.reference()
                              ? tr("Compared with: %1 (dashed)").arg(document_.reference_tag())
                              : QString());
}

void MainWindow::open_dialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open preset"), {}, kPresetFilter);
  if (!path.isEmpty()) open_preset(path);
}

bool MainWindow::save() {
  if (document_.source_is_file()) return save_preset(document_.source());
  return save_as_dialog();
}

bool MainWindow::save_as_dialog() {
  const QString path = QFileDialog::getSaveFileName(this, tr("Save preset"), {}, kPresetFilter);
  return !path.isEmpty() && save_preset(path);
}

void MainWindow::scenario_file_dialog() {
  const QString path = QFileDialog::getOpenFileName(this, tr("Open scenario"), {},
                                                    tr("Scenarios (*.yaml *.yml);;All files (*)"));
  if (!path.isEmpty()) select_scenario(path);
}

void MainWindow::reference_file_dialog() {
  const QString path =
      QFileDialog::getOpenFileName(this, tr("Compare with preset"), {}, kPresetFilter);
  if (!path.isEmpty()) load_reference(path);
}

MainWindow::UnsavedEdits MainWindow::ask_unsaved_edits(const QString& action) {
  const auto answer =
      QMessageBox::question(this, tr("Unsaved changes"),
                            tr("The preset has unsaved edits. Save them before %1?").arg(action),
                            QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel);
  if (answer == QMessageBox::Save) return UnsavedEdits::kSave;
  if (answer == QMessageBox::Discard) return UnsavedEdits::kDiscard;
  return UnsavedEdits::kCancel;
}

bool MainWindow::settle_unsaved_edits(const QString& action) {
  if (document_.undo_stack().isClean()) return true;
  switch (ask_unsaved_edits(action)) {
    case UnsavedEdits::kSave:
      return save();
    case UnsavedEdits::kDiscard:
      return true;
    case UnsavedEdits::kCancel:
      break;
  }
  return false;
}

void MainWindow::closeEvent(QCloseEvent* event) {
  if (!settle_unsaved_edits(tr("closing"))) {
    event->ignore();
    return;
  }
  event->accept();
}

}  // namespace decotune::gui
