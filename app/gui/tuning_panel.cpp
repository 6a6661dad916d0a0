#include "tuning_panel.hpp"

#include <qcustomplot.h>

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QSplitter>
#include <QTableWidget>
#include <QTimer>
#include <QVBoxLayout>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <utility>

#include "decotune/qt/figure_view.hpp"
#include "decotune/workbench/workbench.hpp"
#include "tune_job.hpp"

namespace decotune::gui {

namespace {

using tuning::Aggregation;
using tuning::Algorithm;
using tuning::FreeParameter;
using tuning::Part;
using tuning::Quantity;

/// The objective's weights as the editors list them.
const std::pair<const char*, double tuning::ObjectiveWeights::*> kWeights[] = {
    {"position_rms", &tuning::ObjectiveWeights::position_rms},
    {"position_max", &tuning::ObjectiveWeights::position_max},
    {"velocity_rms", &tuning::ObjectiveWeights::velocity_rms},
    {"settling_time", &tuning::ObjectiveWeights::settling_time},
    {"chatter", &tuning::ObjectiveWeights::chatter},
    {"uncertainty_rms", &tuning::ObjectiveWeights::uncertainty_rms},
    {"tracking_rms", &tuning::ObjectiveWeights::tracking_rms},
    {"control_effort", &tuning::ObjectiveWeights::control_effort},
};

/// The unit a weight's metric is in, for its label.
const char* metric_unit(std::string_view metric) {
  if (metric == "position_rms" || metric == "position_max" || metric == "tracking_rms") return "m";
  if (metric == "velocity_rms" || metric == "chatter") return "m/s";
  if (metric == "settling_time") return "s";
  if (metric == "uncertainty_rms") return "m/s², a flight's N";
  return "N m";
}

constexpr int kQuantityCount = static_cast<int>(Quantity::kKa2) + 1;
constexpr int kAlgorithmCount = static_cast<int>(Algorithm::kAuglag) + 1;
constexpr Aggregation kAggregations[] = {Aggregation::kMean, Aggregation::kWorst,
                                         Aggregation::kMeanPlusKStd, Aggregation::kCvar};

QString qstr(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

/// The shortest text that reads back as the same double ("0.1", "1000", "1e-05").
QString number_text(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return QString::fromLatin1(buffer, static_cast<qsizetype>(r.ptr - buffer));
}

/// A result as the table shows it: six significant digits, a dash for what is not a number
/// (the validation cost without validation seeds).
QString result_text(double v) { return std::isfinite(v) ? QString::number(v, 'g', 6) : "-"; }

/// The number in `edit`'s text, or nullopt with "<field>: expected a number, got '<text>'".
std::optional<double> parse_number(const QString& text, const std::string& field,
                                   std::string* why) {
  bool ok = false;
  const double v = text.trimmed().toDouble(&ok);
  if (ok) return v;
  if (why != nullptr) *why = field + ": expected a number, got '" + text.toStdString() + "'";
  return std::nullopt;
}

QComboBox* quantity_box(Quantity selected) {
  auto* box = new QComboBox;
  for (int i = 0; i < kQuantityCount; ++i) {
    const auto q = static_cast<Quantity>(i);
    box->addItem(qstr(tuning::to_string(q)), i);
  }
  box->setCurrentIndex(static_cast<int>(selected));
  return box;
}

/// "all" (tied: one value for the six channels), then the channels.
QComboBox* channel_box(const std::optional<Channel>& selected) {
  auto* box = new QComboBox;
  box->addItem("all", -1);
  for (Channel c : kAllChannels) box->addItem(qstr(to_string(c)), static_cast<int>(c));
  box->setCurrentIndex(selected ? box->findData(static_cast<int>(*selected)) : 0);
  return box;
}

/// An empty figure of the tab's: log y, the curves added as the run goes.
workbench::Figure run_figure(const char* id, const char* title, const char* x_label,
                             const char* y_label) {
  workbench::Figure f;
  f.id = id;
  f.title = title;
  f.x_label = x_label;
  f.y_label = y_label;
  f.log_y = true;
  return f;
}

constexpr int kRedrawIntervalMs = 100;

/// Whether two presets pose the same tuning problem: everything but the estimators and the
/// control gains (the start set) equal.
bool same_problem(presets::Preset a, const presets::Preset& b) {
  a.estimators = b.estimators;
  a.control = b.control;
  return a == b;
}

}  // namespace

presets::Preset ParameterValues::applied_to(presets::Preset preset) const {
  for (const auto& [parameter, value] : values) {
    tuning::set(preset.estimators, preset.control, parameter, value);
  }
  return preset;
}

TuningPanel::TuningPanel(QWidget* parent) : QWidget(parent) { build_ui(); }

TuningPanel::~TuningPanel() {
  // The result is dropped: the worker skips the before/after evaluations, so the wait is for the
  // evaluation under way at most.
  if (abandon_flag_) abandon_flag_->store(true);
  if (cancel_flag_) cancel_flag_->store(true);
  join_worker();
}

void TuningPanel::build_ui() {
  // The problem, left.
  auto* problem = new QWidget;
  auto* problem_layout = new QVBoxLayout(problem);

  auto* parameters_group = new QGroupBox("Free parameters");
  auto* parameters_layout = new QVBoxLayout(parameters_group);
  parameter_table_ = new QTableWidget(0, 5);
  parameter_table_->setHorizontalHeaderLabels(
      {"parameter", "channel", "lower", "upper", "log scale"});
  parameter_table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  parameter_table_->verticalHeader()->setVisible(false);
  parameter_table_->setMinimumHeight(300);  // the eight default rows
  parameter_table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  parameter_table_->setToolTip(
      "Channel 'all' ties one value across the six channels. Gains are usually searched on a "
      "log scale (both bounds > 0).");
  parameters_layout->addWidget(parameter_table_);
  auto* row_buttons = new QHBoxLayout;
  add_button_ = new QPushButton("Add");
  remove_button_ = new QPushButton("Remove");
  row_buttons->addWidget(add_button_);
  row_buttons->addWidget(remove_button_);
  row_buttons->addStretch();
  parameters_layout->addLayout(row_buttons);
  problem_layout->addWidget(parameters_group);

  auto* objective_group =
      new QGroupBox("Objective: weights of the metrics in a run's cost (metrics in SI units)");
  auto* objective_form = new QFormLayout(objective_group);
  for (const auto& [name, member] : kWeights) {
    auto* edit = new QLineEdit;
    weights_.emplace_back(name, edit);
    objective_form->addRow(QString("%1 (%2)").arg(name, QString::fromUtf8(metric_unit(name))),
                           edit);
  }
  aggregation_ = new QComboBox;
  for (Aggregation a : kAggregations) aggregation_->addItem(qstr(to_string(a)));
  objective_form->addRow("aggregation over the seeds", aggregation_);
  aggregation_k_ = new QLineEdit;
  objective_form->addRow("k (mean-plus-k-std)", aggregation_k_);
  cvar_alpha_ = new QLineEdit;
  objective_form->addRow("alpha (cvar)", cvar_alpha_);
  problem_layout->addWidget(objective_group);

  auto* search_group = new QGroupBox("Search");
  auto* search_form = new QFormLayout(search_group);
  algorithm_ = new QComboBox;
  local_algorithm_ = new QComboBox;
  for (int i = 0; i < kAlgorithmCount; ++i) {
    const auto a = static_cast<Algorithm>(i);
    algorithm_->addItem(qstr(to_string(a)), i);
    if (tuning::is_local(a)) local_algorithm_->addItem(qstr(to_string(a)), i);
  }
  search_form->addRow("algorithm", algorithm_);
  search_form->addRow("local algorithm (mlsl, auglag)", local_algorithm_);
  max_evaluations_ = new QSpinBox;
  max_evaluations_->setRange(1, 10'000'000);
  search_form->addRow("evaluations per search", max_evaluations_);
  training_seeds_ = new QSpinBox;
  training_seeds_->setRange(1, 100'000);
  search_form->addRow("training seeds", training_seeds_);
  validation_seeds_ = new QSpinBox;
  validation_seeds_->setRange(0, 100'000);
  search_form->addRow("validation seeds", validation_seeds_);
  base_seed_ = new QLineEdit;
  search_form->addRow("first seed", base_seed_);
  decoupled_ = new QCheckBox("corrector and observer apart (open loop, mean)");
  search_form->addRow("decoupled", decoupled_);
  warnings_as_constraints_ = new QCheckBox("the warning rules of check are constraints too");
  search_form->addRow("warnings", warnings_as_constraints_);
  threads_ = new QSpinBox;
  threads_->setRange(0, 1024);
  threads_->setSpecialValueText("all cores");
  search_form->addRow("threads", threads_);
  problem_layout->addWidget(search_group);
  problem_layout->addStretch();

  auto* problem_scroll = new QScrollArea;
  problem_scroll->setWidgetResizable(true);
  problem_scroll->setWidget(problem);
  problem_scroll->setMinimumWidth(380);

  // The run, right.
  auto* run = new QWidget;
  auto* run_layout = new QVBoxLayout(run);
  message_ = new QLabel;
  message_->setWordWrap(true);
  message_->setStyleSheet("color: #b00020;");
  message_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  run_layout->addWidget(message_);
  auto* controls = new QHBoxLayout;
  start_button_ = new QPushButton("Start");
  cancel_button_ = new QPushButton("Cancel");
  progress_ = new QProgressBar;
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setFormat("%v / %m evaluations");
  controls->addWidget(start_button_);
  controls->addWidget(cancel_button_);
  controls->addWidget(progress_, 1);
  run_layout->addLayout(controls);
  status_ = new QLabel;
  status_->setWordWrap(true);
  run_layout->addWidget(status_);

  cost_plot_ = new QCustomPlot;
  cost_plot_->setMinimumHeight(180);
  parameter_plot_ = new QCustomPlot;
  parameter_plot_->setMinimumHeight(180);
  auto* plots = new QSplitter(Qt::Vertical);
  plots->addWidget(cost_plot_);
  plots->addWidget(parameter_plot_);
  run_layout->addWidget(plots, 1);

  results_ = new QTableWidget(0, 2);
  results_->setHorizontalHeaderLabels({"before", "after"});
  results_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  results_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  results_->setMinimumHeight(120);
  run_layout->addWidget(results_);
  verdict_ = new QLabel;
  verdict_->setWordWrap(true);
  verdict_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  run_layout->addWidget(verdict_);
  auto* decision = new QHBoxLayout;
  accept_button_ = new QPushButton("Accept");
  accept_button_->setToolTip("Use the tuned set");
  revert_button_ = new QPushButton("Revert");
  revert_button_->setToolTip("Go back to the set the run started from");
  decision->addStretch();
  decision->addWidget(accept_button_);
  decision->addWidget(revert_button_);
  run_layout->addLayout(decision);

  auto* splitter = new QSplitter(Qt::Horizontal);
  splitter->addWidget(problem_scroll);
  splitter->addWidget(run);
  splitter->setStretchFactor(1, 1);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(splitter);

  redraw_timer_ = new QTimer(this);
  redraw_timer_->setSingleShot(true);
  redraw_timer_->setInterval(kRedrawIntervalMs);
  connect(redraw_timer_, &QTimer::timeout, this, &TuningPanel::redraw_plots);

  connect(add_button_, &QPushButton::clicked, this, [this] {
    add_parameter_row({Quantity::kK1, std::nullopt, 1e-2, 1e3, true});
    revalidate();
  });
  connect(remove_button_, &QPushButton::clicked, this, [this] {
    const int row = parameter_table_->currentRow();
    if (row < 0) return;
    parameter_table_->removeRow(row);
    revalidate();
  });
  connect(parameter_table_, &QTableWidget::itemChanged, this, [this] { revalidate(); });
  for (const auto& [name, edit] : weights_) {
    connect(edit, &QLineEdit::textChanged, this, [this] { revalidate(); });
  }
  for (QLineEdit* edit : {aggregation_k_, cvar_alpha_, base_seed_}) {
    connect(edit, &QLineEdit::textChanged, this, [this] { revalidate(); });
  }
  for (QComboBox* box : {aggregation_, algorithm_, local_algorithm_}) {
    connect(box, &QComboBox::currentIndexChanged, this, [this] { revalidate(); });
  }
  for (QSpinBox* box : {max_evaluations_, training_seeds_, validation_seeds_}) {
    connect(box, &QSpinBox::valueChanged, this, [this] { revalidate(); });
  }
  for (QCheckBox* box : {decoupled_, warnings_as_constraints_}) {
    connect(box, &QCheckBox::toggled, this, [this] { revalidate(); });
  }
  connect(start_button_, &QPushButton::clicked, this, &TuningPanel::start);
  connect(cancel_button_, &QPushButton::clicked, this, &TuningPanel::cancel);
  // Both change the run's free parameters only, in whatever set the window has by then.
  connect(accept_button_, &QPushButton::clicked, this, [this] {
    if (!result_) return;
    const tuning::Candidate& tuned = result_->result.tuned;
    ParameterValues v;
    for (const FreeParameter& p : run_parameters_) {
      v.values.emplace_back(p, tuning::get(tuned.estimators, tuned.control, p));
    }
    emit accept_requested(v);
  });
  connect(revert_button_, &QPushButton::clicked, this, [this] {
    if (!result_ || !run_start_) return;
    const presets::Preset& start = *run_start_;
    ParameterValues v;
    for (const FreeParameter& p : run_parameters_) {
      if (p.channel || tuning::is_control(p.quantity)) {
        v.values.emplace_back(p, tuning::get(start.estimators, start.control, p));
        continue;
      }
      // Tied: the run set all six channels, which need not have been equal before it.
      for (Channel c : kAllChannels) {
        FreeParameter own = p;
        own.channel = c;
        v.values.emplace_back(own, tuning::get(start.estimators, start.control, own));
      }
    }
    emit revert_requested(v);
  });

  clear_plots();
  load_spec(loaded_spec_);
}

QLineEdit* TuningPanel::weight_edit(const QString& metric) const {
  for (const auto& [name, edit] : weights_) {
    if (name == metric) return edit;
  }
  return nullptr;
}

void TuningPanel::add_parameter_row(const FreeParameter& p) {
  const QSignalBlocker quiet(parameter_table_);  // no revalidation of a half-made row
  const int row = parameter_table_->rowCount();
  parameter_table_->insertRow(row);
  auto* quantity = quantity_box(p.quantity);
  auto* channel = channel_box(p.channel);
  parameter_table_->setCellWidget(row, kQuantityColumn, quantity);
  parameter_table_->setCellWidget(row, kChannelColumn, channel);
  parameter_table_->setItem(row, kLowerColumn, new QTableWidgetItem(number_text(p.lower)));
  parameter_table_->setItem(row, kUpperColumn, new QTableWidgetItem(number_text(p.upper)));
  auto* log = new QTableWidgetItem;
  log->setFlags(Qt::ItemIsUserCheckable | Qt::ItemIsEnabled | Qt::ItemIsSelectable);
  log->setCheckState(p.log_scale ? Qt::Checked : Qt::Unchecked);
  parameter_table_->setItem(row, kLogColumn, log);
  connect(quantity, &QComboBox::currentIndexChanged, this, [this] { revalidate(); });
  connect(channel, &QComboBox::currentIndexChanged, this, [this] { revalidate(); });
}

void TuningPanel::load_spec(const tuning::TuningSpec& spec) {
  loading_ = true;
  loaded_spec_ = spec;
  parameter_table_->setRowCount(0);
  for (const FreeParameter& p : spec.parameters) add_parameter_row(p);
  const tuning::ObjectiveWeights& w = spec.objective.weights;
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    weights_[i].second->setText(number_text(w.*kWeights[i].second));
  }
  aggregation_->setCurrentText(qstr(to_string(spec.objective.aggregation)));
  aggregation_k_->setText(number_text(spec.objective.k));
  cvar_alpha_->setText(number_text(spec.objective.cvar_alpha));
  algorithm_->setCurrentIndex(algorithm_->findData(static_cast<int>(spec.algorithm)));
  local_algorithm_->setCurrentIndex(
      local_algorithm_->findData(static_cast<int>(spec.local_algorithm)));
  max_evaluations_->setValue(spec.max_evaluations);
  training_seeds_->setValue(spec.training_seeds);
  validation_seeds_->setValue(spec.validation_seeds);
  base_seed_->setText(QString::number(spec.base_seed));
  decoupled_->setChecked(spec.decoupled);
  warnings_as_constraints_->setChecked(spec.constraints.warnings);
  loading_ = false;
  revalidate();
}

std::optional<tuning::TuningSpec> TuningPanel::configured_spec(std::string* why) const {
  tuning::TuningSpec spec = loaded_spec_;
  spec.parameters.clear();
  for (int row = 0; row < parameter_table_->rowCount(); ++row) {
    FreeParameter p;
    const auto* quantity =
        qobject_cast<const QComboBox*>(parameter_table_->cellWidget(row, kQuantityColumn));
    const auto* channel =
        qobject_cast<const QComboBox*>(parameter_table_->cellWidget(row, kChannelColumn));
    const QTableWidgetItem* lower_item = parameter_table_->item(row, kLowerColumn);
    const QTableWidgetItem* upper_item = parameter_table_->item(row, kUpperColumn);
    const QTableWidgetItem* log_item = parameter_table_->item(row, kLogColumn);
    if (quantity == nullptr || channel == nullptr || lower_item == nullptr ||
        upper_item == nullptr || log_item == nullptr) {
      continue;  // a row the table is still filling
    }
    const std::string name = "parameters[" + std::to_string(spec.parameters.size()) + "]";
    p.quantity = static_cast<Quantity>(quantity->currentData().toInt());
    const int c = channel->currentData().toInt();
    if (c >= 0) p.channel = static_cast<Channel>(c);
    const auto lower = parse_number(lower_item->text(), name + ".lower", why);
    if (!lower) return std::nullopt;
    const auto upper = parse_number(upper_item->text(), name + ".upper", why);
    if (!upper) return std::nullopt;
    p.lower = *lower;
    p.upper = *upper;
    p.log_scale = log_item->checkState() == Qt::Checked;
    spec.parameters.push_back(p);
  }
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    const auto v = parse_number(weights_[i].second->text(),
                                std::string("objective.weights.") + kWeights[i].first, why);
    if (!v) return std::nullopt;
    spec.objective.weights.*kWeights[i].second = *v;
  }
  spec.objective.aggregation = kAggregations[std::max(0, aggregation_->currentIndex())];
  const auto k = parse_number(aggregation_k_->text(), "objective.k", why);
  if (!k) return std::nullopt;
  spec.objective.k = *k;
  const auto alpha = parse_number(cvar_alpha_->text(), "objective.cvar_alpha", why);
  if (!alpha) return std::nullopt;
  spec.objective.cvar_alpha = *alpha;
  spec.algorithm = static_cast<Algorithm>(algorithm_->currentData().toInt());
  spec.local_algorithm = static_cast<Algorithm>(local_algorithm_->currentData().toInt());
  spec.max_evaluations = max_evaluations_->value();
  spec.training_seeds = training_seeds_->value();
  spec.validation_seeds = validation_seeds_->value();
  bool seed_ok = false;
  const qulonglong seed = base_seed_->text().trimmed().toULongLong(&seed_ok);
  if (!seed_ok) {
    if (why != nullptr) {
      *why = "seeds.base: expected an unsigned integer, got '" + base_seed_->text().toStdString() +
             "'";
    }
    return std::nullopt;
  }
  spec.base_seed = seed;
  spec.decoupled = decoupled_->isChecked();
  spec.constraints.warnings = warnings_as_constraints_->isChecked();
  if (!spec.is_valid(why)) return std::nullopt;
  return spec;
}

void TuningPanel::revalidate() {
  if (loading_) return;
  std::string why;
  config_valid_ = configured_spec(&why).has_value();
  message_->setText(config_valid_ ? QString() : "Refused: " + QString::fromStdString(why));
  update_buttons();
}

void TuningPanel::update_buttons() {
  start_button_->setEnabled(!running_ && preset_.has_value() && config_valid_);
  cancel_button_->setEnabled(running_ && !cancelling_);
  accept_button_->setEnabled(!running_ && result_ != nullptr);
  revert_button_->setEnabled(!running_ && result_ != nullptr);
  for (QWidget* w : {static_cast<QWidget*>(parameter_table_), static_cast<QWidget*>(add_button_),
                     static_cast<QWidget*>(remove_button_)}) {
    w->setEnabled(!running_);
  }
  for (const auto& [name, edit] : weights_) edit->setEnabled(!running_);
  for (QWidget* w : std::initializer_list<QWidget*>{
           aggregation_, aggregation_k_, cvar_alpha_, algorithm_, local_algorithm_,
           max_evaluations_, training_seeds_, validation_seeds_, base_seed_, decoupled_,
           warnings_as_constraints_, threads_}) {
    w->setEnabled(!running_);
  }
}

void TuningPanel::set_problem(const presets::Preset& preset, const presets::Scenario& scenario) {
  if (preset_ && scenario_ && *scenario_ == scenario && same_problem(*preset_, preset)) {
    preset_ = preset;  // the next run's start; the run under way keeps its own
    return;
  }
  if (running_) {
    // The run under way is dropped: its worker stops at its next evaluation without the
    // before/after evaluations, and its events are ignored (they carry the old run's id).
    abandon_flag_->store(true);
    cancel_flag_->store(true);
    cancelling_ = true;
    ++run_id_;
  }
  preset_ = preset;
  scenario_ = scenario;
  result_.reset();
  run_parameters_.clear();
  run_start_.reset();
  results_->setRowCount(0);
  verdict_->clear();
  status_->clear();
  progress_->setRange(0, 1);
  progress_->setValue(0);
  progress_->setFormat("%v / %m evaluations");
  clear_plots();
  load_spec(preset.tuning);
}

bool TuningPanel::is_running() const { return running_; }

void TuningPanel::start() {
  if (running_) return;
  if (!preset_ || !scenario_) {
    message_->setText("Refused: no preset to tune");
    return;
  }
  std::string why;
  const std::optional<tuning::TuningSpec> spec = configured_spec(&why);
  if (!spec) {
    message_->setText("Refused: " + QString::fromStdString(why));
    return;
  }
  message_->clear();
  result_.reset();
  results_->setRowCount(0);
  verdict_->clear();
  run_parameters_ = spec->parameters;
  run_start_ = preset_;
  clear_plots();
  progress_->setRange(0, spec->max_evaluations);
  progress_->setValue(0);
  progress_->setFormat("%v / %m evaluations");
  status_->setText("Recording the training runs ...");

  running_ = true;
  cancelling_ = false;
  const int run = ++run_id_;
  cancel_flag_ = std::make_shared<std::atomic<bool>>(false);
  abandon_flag_ = std::make_shared<std::atomic<bool>>(false);
  update_buttons();

  cli::TuneJob job{*preset_, *scenario_, *spec};
  const int threads = threads_->value();
  // The worker never touches a widget: it posts its progress and its result to this object,
  // which handles them on the GUI thread (events of an object deleted meanwhile are dropped,
  // and the destructor joins the worker first).
  worker_ = std::thread(
      [this, job = std::move(job), threads, run, flag = cancel_flag_, abandon = abandon_flag_] {
        tuning::TuneOptions options;
        options.threads = threads;
        options.abandon = [abandon] { return abandon->load(); };
        options.progress = [this, run, flag](Part part, const tuning::Progress& p) {
          QMetaObject::invokeMethod(
              this, [this, run, part, p] { on_progress(run, part, p); }, Qt::QueuedConnection);
          return !flag->load();
        };
        std::shared_ptr<cli::TuneJobResult> result;
        QString error;
        try {
          result = std::make_shared<cli::TuneJobResult>(cli::run_tune_job(job, options));
        } catch (const std::exception& e) {
          error = QString::fromStdString(e.what());
        } catch (...) {
          error = "the tuning failed with a non-standard exception";
        }
        QMetaObject::invokeMethod(
            this, [this, run, result, error] { on_finished(run, result, error); },
            Qt::QueuedConnection);
      });
}

void TuningPanel::cancel() {
  if (!running_ || cancelling_) return;
  cancel_flag_->store(true);
  cancelling_ = true;
  status_->setText(status_->text() + " - stopping after the evaluation under way ...");
  update_buttons();
}

void TuningPanel::join_worker() {
  if (worker_.joinable()) worker_.join();
}

void TuningPanel::clear_plots() {
  cost_curves_.clear();
  parameter_curves_.clear();
  for (const FreeParameter& p : run_parameters_) {
    parameter_curves_.push_back({cli::parameter_name(p), {}, {}});
  }
  live_part_.reset();
  evaluations_before_part_ = 0;
  last_part_evaluations_ = 0;
  redraw_timer_->stop();
  redraw_plots();
}

void TuningPanel::redraw_plots() {
  workbench::Figure cost = run_figure("tuning-cost", "Best cost against evaluations",
                                      "evaluation (of the search)", "best cost");
  cost.curves = cost_curves_;
  qt::draw_figure(*cost_plot_, cost);
  workbench::Figure parameters =
      run_figure("tuning-parameters", "Free parameters of the best set so far",
                 "evaluation (of the run)", "value");
  parameters.curves = parameter_curves_;
  qt::draw_figure(*parameter_plot_, parameters);
}

void TuningPanel::on_progress(int run, Part part, const tuning::Progress& p) {
  if (run != run_id_) return;
  if (!live_part_ || *live_part_ != part) {
    if (live_part_) evaluations_before_part_ += last_part_evaluations_;
    live_part_ = part;
    cost_curves_.push_back({std::string(to_string(part)), {}, {}});
  }
  last_part_evaluations_ = p.evaluations;
  workbench::Curve& cost = cost_curves_.back();
  cost.x.push_back(p.evaluations);
  cost.y.push_back(p.best_cost);
  const double run_evaluation = evaluations_before_part_ + p.evaluations;
  for (std::size_t i = 0; i < parameter_curves_.size() && i < p.parameters.size(); ++i) {
    parameter_curves_[i].x.push_back(run_evaluation);
    parameter_curves_[i].y.push_back(p.parameters[i]);
  }

  progress_->setFormat(qstr(to_string(part)) + ": %v / %m evaluations");
  progress_->setValue(std::min(p.evaluations, progress_->maximum()));
  if (!cancelling_) {
    status_->setText(QString("%1: %2 evaluations, best cost %3, last %4, %5 s")
                         .arg(qstr(to_string(part)))
                         .arg(p.evaluations)
                         .arg(result_text(p.best_cost), result_text(p.last_cost))
                         .arg(p.elapsed_s, 0, 'f', 1));
  }
  if (!redraw_timer_->isActive()) redraw_timer_->start();
}

void TuningPanel::on_finished(int run, std::shared_ptr<cli::TuneJobResult> result,
                              const QString& error) {
  join_worker();
  running_ = false;
  cancelling_ = false;
  if (run == run_id_) {
    if (!error.isEmpty()) {
      message_->setText("Refused: " + error);
      status_->setText("Not run.");
    } else {
      result_ = std::move(result);
      show_result();
    }
  }
  update_buttons();
  emit finished();
}

void TuningPanel::show_result() {
  const cli::TuneJobResult& r = *result_;
  const tuning::TuneResult& t = r.result;

  // The cost history as the searches recorded it.
  cost_curves_.clear();
  for (const tuning::SubProblemResult& s : t.sub_problems) {
    workbench::Curve c{std::string(to_string(s.part)), {}, s.summary.history};
    for (std::size_t i = 0; i < s.summary.history.size(); ++i) {
      c.x.push_back(static_cast<double>(i + 1));
    }
    cost_curves_.push_back(std::move(c));
  }
  redraw_timer_->stop();
  redraw_plots();
  if (!t.sub_problems.empty()) {
    const tuning::SubProblemResult& last = t.sub_problems.back();
    progress_->setFormat(qstr(to_string(last.part)) + ": %v / %m evaluations");
    progress_->setValue(std::min(last.summary.evaluations, progress_->maximum()));
  }

  QString status = QString("%1 after %2 evaluations in %3 s%4.")
                       .arg(qstr(to_string(t.termination)))
                       .arg(t.evaluations)
                       .arg(t.elapsed_s, 0, 'f', 1)
                       .arg(t.decoupled ? "; corrector and observer tuned as two searches"
                                        : "; all free parameters tuned as one search");
  for (const tuning::SubProblemResult& s : t.sub_problems) {
    status +=
        "\n" + qstr(to_string(s.part)) + ": " + QString::fromStdString(s.summary.brief_report());
  }
  if (r.stopped) status += "\nStopped before the search finished: the best set so far is kept.";
  status_->setText(status);

  results_->setRowCount(0);
  QStringList rows;
  auto add_row = [this, &rows](const QString& name, double before, double after) {
    const int row = results_->rowCount();
    results_->insertRow(row);
    results_->setItem(row, 0, new QTableWidgetItem(result_text(before)));
    results_->setItem(row, 1, new QTableWidgetItem(result_text(after)));
    rows << name;
  };
  add_row("cost, training seeds", t.initial_cost, t.final_cost);
  add_row("cost, validation seeds", t.initial_validation_cost, t.final_validation_cost);
  for (const FreeParameter& p : run_parameters_) {
    add_row(QString::fromStdString(cli::parameter_name(p)),
            tuning::get(t.initial.estimators, t.initial.control, p),
            tuning::get(t.tuned.estimators, t.tuned.control, p));
  }
  results_->setVerticalHeaderLabels(rows);

  auto list = [](const std::vector<std::string>& ids) {
    if (ids.empty()) return QString("all satisfied");
    QStringList names;
    for (const std::string& id : ids) names << QString::fromStdString(id);
    return QString("%1 violated: %2").arg(ids.size()).arg(names.join(", "));
  };
  verdict_->setText(QString("Constraints before: %1.\nConstraints after: %2.")
                        .arg(list(r.violated_before), list(r.violated_after)));
}

}  // namespace decotune::gui
