#include "export_dialog.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QSpinBox>
#include <QVBoxLayout>
#include <exception>
#include <filesystem>
#include <string>

namespace decotune::gui {

namespace {

using cli::ExportFormat;

constexpr ExportFormat kFormats[] = {ExportFormat::kCHeader,   ExportFormat::kJson,
                                     ExportFormat::kPx4Params, ExportFormat::kArduPilotParam,
                                     ExportFormat::kPx4Module, ExportFormat::kArduPilotLibrary};

/// The file (or for a folder format the folder) name the dialog proposes for a format: for
/// px4-module the folder name the module has in a PX4 tree (src/modules/decotune), for
/// ardupilot-library the library's (libraries/AP_Decotune).
QString default_file_name(ExportFormat f) {
  switch (f) {
    case ExportFormat::kCHeader:
      return "decotune_params.h";
    case ExportFormat::kJson:
      return "decotune_params.json";
    case ExportFormat::kPx4Params:
      return "decotune.params";
    case ExportFormat::kArduPilotParam:
      return "decotune.param";
    case ExportFormat::kPx4Module:
      return "decotune";
    case ExportFormat::kArduPilotLibrary:
      return "AP_Decotune";
  }
  return "decotune_params.h";
}

QString file_filter(ExportFormat f) {
  switch (f) {
    case ExportFormat::kCHeader:
      return "C headers (*.h)";
    case ExportFormat::kJson:
      return "JSON (*.json)";
    case ExportFormat::kPx4Params:
      return "QGroundControl parameters (*.params)";
    case ExportFormat::kArduPilotParam:
      return "ArduPilot parameters (*.param)";
    case ExportFormat::kPx4Module:
    case ExportFormat::kArduPilotLibrary:
      return {};
  }
  return {};
}

QString format_description(ExportFormat f) {
  switch (f) {
    case ExportFormat::kCHeader:
      return "the parameter header; decotune_estimators.h and decotune_estimators.c, the "
             "reference C implementation, are written beside it";
    case ExportFormat::kJson:
      return "the set as one JSON document";
    case ExportFormat::kPx4Params:
      return "a PX4 parameter file for QGroundControl";
    case ExportFormat::kArduPilotParam:
      return "an ArduPilot parameter file";
    case ExportFormat::kPx4Module:
      return "a folder with a PX4 module that declares the parameters and steps the estimators "
             "with the vehicle's measurements: module.yaml, decotune_module.cpp, CMakeLists.txt, "
             "Kconfig and the reference implementation (docs/firmware.md 3.1)";
    case ExportFormat::kArduPilotLibrary:
      return "a folder with the ArduPilot library AP_Decotune, which declares the parameters: "
             "AP_Decotune.h, AP_Decotune.cpp and the reference implementation (docs/firmware.md "
             "3.2)";
  }
  return {};
}

std::filesystem::path to_path(const QString& path) {
  return std::filesystem::path(path.toStdString());
}

/// The origin the files record: `source`, marked when `preset` is not the set `source` holds (a
/// parameter edited in the window, an accepted tuning), so that the content hash is not the only
/// sign of it. The source is read again to tell.
std::string recorded_source(const presets::Preset& preset, const QString& source) {
  const std::string name = source.toStdString();
  try {
    if (presets::load_preset(name) == preset) return name;
  } catch (const std::exception&) {
    return name + " (could not be read again; the set may differ from it)";
  }
  return name + " (edited in decotune-gui)";
}

}  // namespace

ExportDialog::ExportDialog(const presets::Preset& preset, const QString& preset_source,
                           QWidget* parent)
    : QDialog(parent),
      preset_(preset),
      provenance_(cli::export_provenance(preset, recorded_source(preset, preset_source))) {
  setWindowTitle("Export the estimators");

  format_ = new QComboBox;
  for (ExportFormat f : kFormats) {
    format_->addItem(
        QString::fromLatin1(to_string(f).data(), static_cast<qsizetype>(to_string(f).size())),
        static_cast<int>(f));
  }
  auto* format_help = new QLabel;
  format_help->setWordWrap(true);

  path_ = new QLineEdit(QDir::current().filePath(default_file_name(ExportFormat::kCHeader)));
  browse_ = new QPushButton("Browse...");
  auto* path_row = new QHBoxLayout;
  path_row->addWidget(path_, 1);
  path_row->addWidget(browse_);
  auto* path_label = new QLabel;

  vehicle_id_ = new QSpinBox;
  vehicle_id_->setRange(cli::kMinVehicleId, cli::kMaxVehicleId);
  vehicle_id_->setValue(cli::ExportOptions{}.vehicle_id);
  vehicle_id_->setToolTip(
      "The MAVLink system id of the vehicle (its MAV_SYS_ID), the file's Vehicle-Id column: "
      "QGroundControl refuses a file for another vehicle (--vehicle-id)");

  preview_label_ = new QLabel;

  preview_ = new QPlainTextEdit;
  preview_->setReadOnly(true);
  preview_->setLineWrapMode(QPlainTextEdit::NoWrap);
  preview_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
  preview_->setMinimumSize(640, 240);

  refusal_ = new QLabel;
  refusal_->setWordWrap(true);
  refusal_->setStyleSheet("color: #b00020;");
  refusal_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  force_ = new QCheckBox("Force: export anyway and record the failed rules in the file");

  status_ = new QLabel;
  status_->setWordWrap(true);
  status_->setTextInteractionFlags(Qt::TextSelectableByMouse);

  auto* buttons = new QDialogButtonBox;
  export_ = buttons->addButton("Export", QDialogButtonBox::AcceptRole);
  buttons->addButton(QDialogButtonBox::Close);

  form_ = new QFormLayout;
  form_->addRow("Format", format_);
  form_->addRow("", format_help);
  form_->addRow(path_label, path_row);
  form_->addRow("Vehicle id", vehicle_id_);
  auto* layout = new QVBoxLayout(this);
  layout->addLayout(form_);
  layout->addWidget(preview_label_);
  layout->addWidget(preview_, 1);
  // The rules can be many (two per channel): the refusal scrolls rather than push the rest off.
  auto* refusal_area = new QScrollArea;
  refusal_area->setWidgetResizable(true);
  refusal_area->setFrameShape(QFrame::NoFrame);
  refusal_area->setWidget(refusal_);
  refusal_area->setMaximumHeight(160);
  layout->addWidget(refusal_area);
  layout->addWidget(force_);
  layout->addWidget(status_);
  layout->addWidget(buttons);

  const bool refused = !provenance_.failed_rules.empty();
  if (refused) {
    QString text = QString(
                       "Refusing to export: the set fails %1 error-severity rule(s) of "
                       "decotune check (the estimator is undefined or unstable). Force "
                       "exports it anyway and records them in the file:")
                       .arg(provenance_.failed_rules.size());
    for (const std::string& r : provenance_.failed_rules) {
      text += "\n  " + QString::fromStdString(r);
    }
    refusal_->setText(text);
  }
  refusal_->setVisible(refused);
  refusal_area->setVisible(refused);
  force_->setVisible(refused);

  // What follows the format: the proposed name, the help, the path's label and the vehicle id.
  auto follow_format = [this, format_help, path_label] {
    format_help->setText(format_description(format()));
    path_label->setText(cli::writes_folder(format()) ? "Output folder" : "Output file");
    form_->setRowVisible(vehicle_id_, format() == ExportFormat::kPx4Params);
  };
  connect(format_, &QComboBox::currentIndexChanged, this, [this, follow_format](int) {
    // A proposed name follows the format; a name the user chose stays.
    const QFileInfo info(path_->text());
    for (ExportFormat f : kFormats) {
      if (info.fileName() == default_file_name(f) && f != format()) {
        path_->setText(info.dir().filePath(default_file_name(format())));
        break;
      }
    }
    follow_format();
    update_preview();
  });
  connect(path_, &QLineEdit::textChanged, this, [this] { update_state(); });
  connect(vehicle_id_, &QSpinBox::valueChanged, this, [this](int) { update_preview(); });
  connect(force_, &QCheckBox::toggled, this, [this] { update_state(); });
  connect(browse_, &QPushButton::clicked, this, &ExportDialog::browse);
  // The dialog stays open after an export: the status line lists what it wrote, and another
  // format (the module, then its parameter file) can follow.
  connect(export_, &QPushButton::clicked, this, [this] { export_to(path_->text()); });
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);

  follow_format();
  update_preview();
}

ExportFormat ExportDialog::format() const {
  return static_cast<ExportFormat>(format_->currentData().toInt());
}

void ExportDialog::set_format(ExportFormat f) {
  format_->setCurrentIndex(format_->findData(static_cast<int>(f)));
}

cli::ExportOptions ExportDialog::options() const {
  cli::ExportOptions o;
  if (format() == ExportFormat::kPx4Params) o.vehicle_id = vehicle_id_->value();
  return o;
}

void ExportDialog::update_preview() {
  // The text does not depend on where it goes, so the preview needs no valid path.
  try {
    const std::vector<cli::ExportFile> files = cli::export_files(
        preset_.estimators, provenance_, format(), to_path(default_file_name(format())), options());
    preview_->setPlainText(QString::fromStdString(files.back().text));
    if (cli::writes_folder(format())) {
      QStringList others;
      for (std::size_t i = 0; i + 1 < files.size(); ++i) {
        others << QString::fromStdString(files[i].path.filename().string());
      }
      preview_label_->setText(
          QString("Preview of %1, the file that names the parameters (the folder also gets %2):")
              .arg(QString::fromStdString(files.back().path.filename().string()),
                   others.join(", ")));
    } else {
      preview_label_->setText("Preview of the output file:");
    }
    preview_ok_ = true;
  } catch (const std::exception& e) {
    preview_->setPlainText(QString());
    status_->setText(QString::fromStdString(e.what()));
    preview_ok_ = false;
  }
  update_state();
}

void ExportDialog::update_state() {
  const std::string problem = cli::export_target_problem(format(), to_path(path_->text()));
  if (preview_ok_) {
    const QString what = cli::writes_folder(format()) ? "Output folder: " : "Output file: ";
    status_->setText(problem.empty() ? QString() : what + QString::fromStdString(problem));
  }
  export_->setEnabled(preview_ok_ && problem.empty() &&
                      !cli::export_refused(provenance_, force_->isChecked()));
}

void ExportDialog::browse() {
  QString chosen;
  if (cli::writes_folder(format())) {
    // An existing folder (the chooser can make a new one); a folder typed in the path that
    // does not exist yet is created by the export.
    const QFileInfo info(path_->text());
    chosen = QFileDialog::getExistingDirectory(this, "Export into the folder",
                                               info.exists() ? info.filePath() : info.path());
  } else {
    chosen = QFileDialog::getSaveFileName(this, "Export to", path_->text(), file_filter(format()));
  }
  if (!chosen.isEmpty()) path_->setText(chosen);
}

bool ExportDialog::export_to(const QString& path, QString* error) {
  written_.clear();
  QString message;
  try {
    for (const std::filesystem::path& p :
         cli::export_set(preset_.estimators, provenance_, format(), to_path(path),
                         force_->isChecked(), options())) {
      written_.push_back(QString::fromStdString(p.string()));
    }
    QStringList names;
    for (const QString& p : written_) names << p;
    status_->setText(written_.size() == 1
                         ? "Wrote " + names.front() + "."
                         : QString("Wrote %1 files:\n").arg(written_.size()) + names.join("\n"));
    return true;
  } catch (const cli::ExportRefused&) {
    message = refusal_->text();
  } catch (const std::exception& e) {
    message = "Not exported: " + QString::fromStdString(e.what());
  }
  status_->setText(message);
  if (error != nullptr) *error = message;
  return false;
}

}  // namespace decotune::gui
