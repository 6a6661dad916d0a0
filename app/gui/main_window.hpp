#pragma once
// The workbench window: the parameter editor (left), the plots (centre, with the tuning tab),
// the rules (bottom); the menus for files (export included), undo/redo, the scenario and the
// compared set. It
// wires the panels to the document and to the live controller and computes nothing itself.
#include <QMainWindow>
#include <QString>

#include "document.hpp"
#include "live_controller.hpp"

class QAction;
class QComboBox;
class QLabel;
class QMessageBox;
class QScrollArea;

namespace decotune::gui {

class ParameterEditor;
class PlotArea;
class RecentFiles;
class RulePanel;
class VerificationPanel;
class TuningPanel;

class MainWindow : public QMainWindow {
  Q_OBJECT

 public:
  /// The answer to "save the unsaved edits?" before they would be lost.
  enum class UnsavedEdits { kSave, kDiscard, kCancel };

  /// Starts with the built-in preset "paper".
  explicit MainWindow(QWidget* parent = nullptr);
  ~MainWindow() override;

  /// Opens a preset by name or path; on failure shows the loader's message (see last_error())
  /// and changes nothing. With unsaved edits it first asks whether to save them
  /// (ask_unsaved_edits()); Cancel, or a save that fails, opens nothing.
  bool open_preset(const QString& name_or_path);
  /// Saves the preset to `path`; on failure shows why.
  bool save_preset(const QString& path);
  /// Selects the simulated scenario ("" for the preset's own); quadrotor flights are refused.
  bool select_scenario(const QString& name_or_path);
  /// Compares with a second preset (by name or path), or with the current set as it is now.
  bool load_reference(const QString& name_or_path);
  void set_current_as_reference();
  void clear_reference();

  Document& document() noexcept { return document_; }
  LiveController& controller() noexcept { return controller_; }
  ParameterEditor* editor() const noexcept { return editor_; }
  RulePanel* rules() const noexcept { return rules_; }
  VerificationPanel* verification() const noexcept { return verification_; }
  PlotArea* plots() const noexcept { return plots_; }
  /// The panel of the "Tuning" tab (of the plot area), and the tab itself.
  TuningPanel* tuning() const noexcept { return tuning_; }
  QScrollArea* tuning_tab() const noexcept { return tuning_tab_; }
  /// File > Export: opens the export dialog for the current set (non-modal).
  QAction* export_action() const noexcept { return export_action_; }
  /// The last error shown ("" when none was).
  const QString& last_error() const noexcept { return last_error_; }
  /// Whether the latest generation's fast (and slow) stage has been drawn.
  bool live_drawn() const noexcept { return live_drawn_; }
  bool extended_drawn() const noexcept { return extended_drawn_; }

 signals:
  /// The plots and rules show the latest edit's fast stage (extended == false) or its slow stage.
  void results_drawn(bool extended);
  /// The latest edit could not be computed.
  void computation_failed(const QString& message);

 protected:
  /// Closing asks about unsaved edits as opening does (ask_unsaved_edits()).
  void closeEvent(QCloseEvent* event) override;
  /// Asks whether to save the unsaved edits before `action` ("closing", "opening 'x'"): a modal
  /// question box. Overridden by the tests, which answer without a dialog.
  virtual UnsavedEdits ask_unsaved_edits(const QString& action);

 private:
  /// Whether the unsaved edits (and the undo history) may go before `action`: true when there
  /// are none, or they were saved, or discarded; false when cancelled or the save failed.
  bool settle_unsaved_edits(const QString& action);
  void build_menus();
  void wire();
  void recompute();
  void show_error(const QString& title, const QString& message);
  void update_title();
  void update_scenario_box();
  void update_compare_label();
  void open_dialog();
  bool save();
  bool save_as_dialog();
  void scenario_file_dialog();
  void reference_file_dialog();
  void on_live(const LiveUpdate& update);
  void on_extended(const ExtendedUpdate& update);
  void on_failed(const FailedUpdate& update);
  /// Gives the tuning tab the current set and scenario (after a parameter edit, the set its
  /// next run starts from; its editors, run and result stay).
  void refresh_tuning_problem();
  void open_export_dialog();

  Document document_;
  LiveController controller_;
  ParameterEditor* editor_{nullptr};
  RulePanel* rules_{nullptr};
  VerificationPanel* verification_{nullptr};
  PlotArea* plots_{nullptr};
  RecentFiles* recent_{nullptr};
  TuningPanel* tuning_{nullptr};
  QScrollArea* tuning_tab_{nullptr};
  QAction* export_action_{nullptr};
  QComboBox* scenario_box_{nullptr};
  QLabel* status_{nullptr};
  QLabel* compare_label_{nullptr};
  QMessageBox* error_box_{nullptr};
  QString last_error_;
  bool live_drawn_{false};
  bool extended_drawn_{false};
};

}  // namespace decotune::gui
