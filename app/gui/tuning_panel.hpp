#pragma once
// The workbench's Tuning tab: the tuning problem of a preset (free parameters with their bounds,
// scale and channel, the objective, the algorithm, the seeds and the budget) configured from its
// `tuning:` section, run by tune_job (the run `decotune tune` makes) in a worker thread, with a
// progress bar, Cancel, the live cost history and parameter traces, and afterwards the costs
// before and after on the training and validation seeds, the constraint verdict, Accept and
// Revert. Every number it shows comes from tuning's Progress and the TuneResult.
#include <QWidget>
#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "decotune/tuning/problem.hpp"
#include "decotune/tuning/tune.hpp"
#include "decotune/workbench/workbench.hpp"

class QCheckBox;
class QComboBox;
class QCustomPlot;
class QLabel;
class QLineEdit;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QTableWidget;
class QTimer;

namespace decotune::cli {
struct TuneJobResult;
}

namespace decotune::gui {

/// Values for some parameters of a set: what Accept and Revert change in the window's current
/// set. Every number not listed stays as it is there (edits made during or after the run too).
struct ParameterValues {
  /// Each parameter with its value; a tied estimator parameter (no channel) is set on all six.
  std::vector<std::pair<decotune::tuning::FreeParameter, double>> values;
  /// `preset` with these values set by tuning::set, the rest unchanged.
  decotune::presets::Preset applied_to(decotune::presets::Preset preset) const;
};

class TuningPanel : public QWidget {
  Q_OBJECT

 public:
  /// The columns of parameter_table(): the quantity and the channel are combo boxes (channel
  /// "all" ties the value across the six channels), the bounds are text, the scale a check box.
  enum Column { kQuantityColumn, kChannelColumn, kLowerColumn, kUpperColumn, kLogColumn };

  explicit TuningPanel(QWidget* parent = nullptr);
  /// Abandons a running tuning (no before/after evaluations) and waits for its worker, which
  /// ends after the evaluation under way.
  ~TuningPanel() override;
  TuningPanel(const TuningPanel&) = delete;
  TuningPanel& operator=(const TuningPanel&) = delete;

  /// The problem to configure and run: the editors show preset.tuning; the next run starts from
  /// the preset's set on `scenario`. When only the preset's estimators or control gains differ
  /// from the last problem's (an edit, an accepted result), only the set the next run starts
  /// from changes: the editors, a run under way and the result shown are kept. Otherwise (a
  /// `tuning:` section, scenario or any other field of the preset changed) the editors are
  /// filled again, a run under way is abandoned (it ends after the evaluation under way, without
  /// the before/after evaluations) and the result is dropped.
  void set_problem(const decotune::presets::Preset& preset,
                   const decotune::presets::Scenario& scenario);
  /// Whether a run is under way (from start() until its worker has ended).
  bool is_running() const;

  /// The spec the editors describe, or nullopt with the reason (a field that is not a number,
  /// or what TuningSpec::is_valid says) in *why.
  std::optional<decotune::tuning::TuningSpec> configured_spec(std::string* why = nullptr) const;
  /// The last finished run's result (nullptr before one, and after set_problem with a new
  /// problem).
  const decotune::cli::TuneJobResult* result() const noexcept { return result_.get(); }

  // The widgets, for the window's layout and for tests.
  QTableWidget* parameter_table() const noexcept { return parameter_table_; }
  QPushButton* add_parameter_button() const noexcept { return add_button_; }
  QPushButton* remove_parameter_button() const noexcept { return remove_button_; }
  QComboBox* algorithm_box() const noexcept { return algorithm_; }
  QComboBox* aggregation_box() const noexcept { return aggregation_; }
  QSpinBox* max_evaluations_box() const noexcept { return max_evaluations_; }
  QSpinBox* training_seeds_box() const noexcept { return training_seeds_; }
  QSpinBox* validation_seeds_box() const noexcept { return validation_seeds_; }
  QSpinBox* threads_box() const noexcept { return threads_; }
  /// The weight of an objective metric: "position_rms", ..., "control_effort".
  QLineEdit* weight_edit(const QString& metric) const;
  QPushButton* start_button() const noexcept { return start_button_; }
  QPushButton* cancel_button() const noexcept { return cancel_button_; }
  QPushButton* accept_button() const noexcept { return accept_button_; }
  QPushButton* revert_button() const noexcept { return revert_button_; }
  QProgressBar* progress_bar() const noexcept { return progress_; }
  /// Why the configuration is refused, or why the last run could not start; empty otherwise.
  QLabel* message_label() const noexcept { return message_; }
  /// During a run: the part, evaluations, best cost, time; after it: the termination.
  QLabel* status_label() const noexcept { return status_; }
  /// Rows "cost, training seeds", "cost, validation seeds", then each free parameter;
  /// columns "before", "after".
  QTableWidget* results_table() const noexcept { return results_; }
  /// The constraints violated before and after.
  QLabel* verdict_label() const noexcept { return verdict_; }
  /// Best cost against evaluations, one graph per search ("corrector", "observer" or "all").
  QCustomPlot* cost_plot() const noexcept { return cost_plot_; }
  /// Each free parameter of the best set so far against the evaluations of the whole run.
  QCustomPlot* parameter_plot() const noexcept { return parameter_plot_; }

 public slots:
  /// Starts a run of the configured problem in a worker thread; refused (with the reason in
  /// message_label()) when the configuration is invalid or a run is under way.
  void start();
  /// Asks the run to stop after the evaluation under way; the best set so far is kept.
  void cancel();

 signals:
  /// Accept: the run's free parameters with their tuned values.
  void accept_requested(const decotune::gui::ParameterValues& tuned);
  /// Revert: the run's free parameters with their values in the set the run started from (a
  /// tied one per channel, as each channel had it).
  void revert_requested(const decotune::gui::ParameterValues& start);
  /// A run has ended (finished, cancelled or refused by the tuning library).
  void finished();

 private:
  void build_ui();
  void load_spec(const decotune::tuning::TuningSpec& spec);
  void add_parameter_row(const decotune::tuning::FreeParameter& p);
  void revalidate();
  void update_buttons();
  void clear_plots();
  void redraw_plots();
  void on_progress(int run, decotune::tuning::Part part, const decotune::tuning::Progress& p);
  void on_finished(int run, std::shared_ptr<decotune::cli::TuneJobResult> result,
                   const QString& error);
  void show_result();
  void join_worker();

  // The problem.
  std::optional<decotune::presets::Preset> preset_;
  std::optional<decotune::presets::Scenario> scenario_;
  /// The free parameters of the run under way or last run (the traces' and results' rows).
  std::vector<decotune::tuning::FreeParameter> run_parameters_;
  /// The preset the run under way or last run started from (Revert's values).
  std::optional<decotune::presets::Preset> run_start_;

  // The run.
  std::thread worker_;
  std::shared_ptr<std::atomic<bool>> cancel_flag_;
  /// Set when the run's result will be dropped (TuneOptions::abandon).
  std::shared_ptr<std::atomic<bool>> abandon_flag_;
  bool running_{false};
  bool cancelling_{false};
  int run_id_{0};  ///< the current run's; events of an older run are dropped
  std::shared_ptr<decotune::cli::TuneJobResult> result_;
  // Bookkeeping of the live plots: the part shown, the evaluations of the parts before it.
  std::optional<decotune::tuning::Part> live_part_;
  int evaluations_before_part_{0};
  int last_part_evaluations_{0};
  // What the plots show: the best cost per search, the free parameters over the run.
  std::vector<decotune::workbench::Curve> cost_curves_;
  std::vector<decotune::workbench::Curve> parameter_curves_;
  QTimer* redraw_timer_{nullptr};  ///< redraws at most every 100 ms during a run
  bool config_valid_{false};

  // Widgets.
  QTableWidget* parameter_table_{nullptr};
  QPushButton* add_button_{nullptr};
  QPushButton* remove_button_{nullptr};
  std::vector<std::pair<QString, QLineEdit*>> weights_;
  QComboBox* aggregation_{nullptr};
  QLineEdit* aggregation_k_{nullptr};
  QLineEdit* cvar_alpha_{nullptr};
  QComboBox* algorithm_{nullptr};
  QComboBox* local_algorithm_{nullptr};
  QSpinBox* max_evaluations_{nullptr};
  QSpinBox* training_seeds_{nullptr};
  QSpinBox* validation_seeds_{nullptr};
  QLineEdit* base_seed_{nullptr};
  QSpinBox* threads_{nullptr};
  QCheckBox* decoupled_{nullptr};
  QCheckBox* warnings_as_constraints_{nullptr};
  QPushButton* start_button_{nullptr};
  QPushButton* cancel_button_{nullptr};
  QPushButton* accept_button_{nullptr};
  QPushButton* revert_button_{nullptr};
  QProgressBar* progress_{nullptr};
  QLabel* message_{nullptr};
  QLabel* status_{nullptr};
  QTableWidget* results_{nullptr};
  QLabel* verdict_{nullptr};
  QCustomPlot* cost_plot_{nullptr};
  QCustomPlot* parameter_plot_{nullptr};
  /// The spec set_problem loaded: the fields the editors do not show are carried over from it.
  decotune::tuning::TuningSpec loaded_spec_;
  bool loading_{false};  ///< the editors are being filled: no revalidation per field
};

}  // namespace decotune::gui
