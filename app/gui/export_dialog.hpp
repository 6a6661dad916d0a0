#pragma once
// The workbench's export dialog: a preset's estimators in any format of `decotune export`
// (c-header, json, px4-params, ardupilot-param, and the folders px4-module and
// ardupilot-library), with the output file or folder, the vehicle id of a px4-params file
// (--vehicle-id), a live preview of the text to be written (for c-header the parameter header,
// for a folder the file that names the parameters), the refusal when the set fails an
// error-severity rule (Force exports it anyway, as --force), and Export, after which the dialog
// stays open and lists the files written. It writes what `decotune export` writes, by the same
// function (export_set in the app's export.hpp).
#include <QDialog>
#include <QString>
#include <optional>
#include <vector>

#include "decotune/presets/presets.hpp"
#include "export.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QLineEdit;
class QFormLayout;
class QPlainTextEdit;
class QPushButton;
class QSpinBox;

namespace decotune::gui {

class ExportDialog : public QDialog {
  Q_OBJECT

 public:
  /// `preset_source` is what the header records as the preset's origin (the file it was loaded
  /// from, or a built-in's name), as --preset does for `decotune export`. It is read again: when
  /// `preset` differs from the preset it holds (edited in the window), the origin is recorded as
  /// "<source> (edited in decotune-gui)"; when it cannot be read, as "<source> (could not be
  /// read again; the set may differ from it)".
  ExportDialog(const decotune::presets::Preset& preset, const QString& preset_source,
               QWidget* parent = nullptr);

  /// Writes the export in the chosen format (with Force, and for px4-params the vehicle id) to
  /// `path`, a file or for px4-module and ardupilot-library a folder, all files or none, as
  /// `decotune export --out path` does, and lists the files written in status_label(). False,
  /// with the reason in *error and in status_label(), when the path cannot take it, the set is
  /// refused or a file cannot be written (nothing is left behind then).
  bool export_to(const QString& path, QString* error = nullptr);

  /// The chosen format.
  decotune::cli::ExportFormat format() const;
  void set_format(decotune::cli::ExportFormat format);
  /// The error-severity rules the preset's set fails (empty: no refusal).
  const std::vector<std::string>& failed_rules() const noexcept { return provenance_.failed_rules; }
  /// The paths the last successful export wrote, in order.
  const std::vector<QString>& written() const noexcept { return written_; }

  // The widgets, for tests.
  QComboBox* format_box() const noexcept { return format_; }
  QLineEdit* path_edit() const noexcept { return path_; }
  QPushButton* browse_button() const noexcept { return browse_; }
  /// The MAVLink system id a px4-params file is for (--vehicle-id, 1..255, default 1); shown
  /// for px4-params only.
  QSpinBox* vehicle_id_box() const noexcept { return vehicle_id_; }
  /// The text the chosen format writes to the output file (for a folder format, to the file
  /// that names the parameters: module.yaml, AP_Decotune.cpp).
  QPlainTextEdit* preview() const noexcept { return preview_; }
  /// What the preview shows ("Preview of the output file:", "Preview of module.yaml, ...").
  QLabel* preview_label() const noexcept { return preview_label_; }
  /// The refusal and the failed rules; hidden when the set passes every error-severity rule.
  QLabel* refusal_label() const noexcept { return refusal_; }
  QCheckBox* force_box() const noexcept { return force_; }
  QPushButton* export_button() const noexcept { return export_; }
  /// Why the path cannot be used or the last export failed, or what it wrote.
  QLabel* status_label() const noexcept { return status_; }

 private:
  void update_preview();
  void update_state();
  void browse();
  /// What the chosen format takes beyond the set: the vehicle id for px4-params.
  decotune::cli::ExportOptions options() const;

  decotune::presets::Preset preset_;
  decotune::cli::ExportProvenance provenance_;
  std::vector<QString> written_;

  QComboBox* format_{nullptr};
  QFormLayout* form_{nullptr};
  QLineEdit* path_{nullptr};
  QPushButton* browse_{nullptr};
  QSpinBox* vehicle_id_{nullptr};
  QLabel* preview_label_{nullptr};
  QPlainTextEdit* preview_{nullptr};
  QLabel* refusal_{nullptr};
  QCheckBox* force_{nullptr};
  QPushButton* export_{nullptr};
  QLabel* status_{nullptr};
  bool preview_ok_{false};  ///< the format can carry the set (export_files did not refuse it)
};

}  // namespace decotune::gui
