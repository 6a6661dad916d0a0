#pragma once
// Every prediction of the analysis beside its measurement on the estimator simulated (the
// workbench's slower stage, analysis::verify_channel; `decotune analyze --verify` prints the
// same): one row per quantity with its prediction, its measurement, whether they agree within
// the stated tolerance and what predicted and measured it. Disagreements are highlighted; a
// quantity the models cannot predict shows "-" and says why.
#include <QWidget>
#include <optional>

#include "decotune/analysis/verification.hpp"

class QLabel;
class QTableWidget;

namespace decotune::gui {

class VerificationPanel : public QWidget {
  Q_OBJECT

 public:
  enum Column { kQuantity, kPredicted, kMeasured, kAgrees, kTolerance, kModel, kCount };

  explicit VerificationPanel(QWidget* parent = nullptr);

  void show_verification(const analysis::Verification& verification);
  /// Nothing measured for the current set (an edit is being computed, or it failed).
  void clear(const QString& why);

  /// The row of quantity `id`, or -1.
  int row_of(const QString& id) const;
  QTableWidget* table() const noexcept { return table_; }
  QLabel* summary() const noexcept { return summary_; }

 private:
  QLabel* summary_;
  QTableWidget* table_;
};

}  // namespace decotune::gui
