#include "verification_panel.hpp"

#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>

#include "read_only_table.hpp"

namespace decotune::gui {
namespace {

QString q(const std::string& s) { return QString::fromStdString(s); }
QString number(const std::optional<double>& v) {
  return v ? QString::number(*v, 'g', 4) : QStringLiteral("-");
}
const QColor kDisagreeFill(255, 205, 205);

}  // namespace

VerificationPanel::VerificationPanel(QWidget* parent) : QWidget(parent) {
  summary_ = new QLabel(tr("Not measured yet"));
  summary_->setObjectName("verification_summary");
  summary_->setWordWrap(true);
  table_ = make_read_only_table("verification_table",
                                {tr("Quantity"), tr("Predicted"), tr("Measured"), tr("Agree"),
                                 tr("Tolerance"), tr("Predicted by")});
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addWidget(summary_);
  layout->addWidget(table_);
}

void VerificationPanel::show_verification(const analysis::Verification& v) {
  table_->setRowCount(0);
  int disagree = 0, unpredicted = 0;
  for (const analysis::VerifiedQuantity& x : v.quantities) {
    const int row = table_->rowCount();
    table_->insertRow(row);
    if (!x.agrees) ++unpredicted;
    if (x.agrees && !*x.agrees) ++disagree;
    const QString cells[kCount] = {
        q(x.id) + " (" + q(x.unit) + ")",
        number(x.predicted),
        number(x.measured),
        !x.agrees ? QStringLiteral("-") : (*x.agrees ? tr("yes") : tr("NO")),
        QString::number(x.tolerance, 'g', 3),
        q(x.model),
    };
    for (int c = 0; c < kCount; ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      item->setToolTip(c == kModel || c == kMeasured
                           ? q(x.model) + "\n" + tr("Measured: ") + q(x.measurement)
                           : cells[c]);
      if (x.agrees && !*x.agrees) item->setBackground(kDisagreeFill);
      table_->setItem(row, c, item);
    }
  }
  table_->resizeColumnsToContents();
  QString text = disagree == 0
                     ? tr("Every prediction agrees with its measurement (%1 quantities)")
                           .arg(v.quantities.size() - static_cast<std::size_t>(unpredicted))
                     : tr("%1 prediction(s) disagree with the estimator simulated").arg(disagree);
  if (unpredicted > 0) text += tr("; %1 measured without a prediction").arg(unpredicted);
  int measured_rules = 0;
  for (const analysis::Rule& r : v.rules) measured_rules += r.source == "measured";
  if (measured_rules > 0) text += tr("; %1 rule(s) use the measured value").arg(measured_rules);
  summary_->setText(text);
  summary_->setStyleSheet(disagree > 0 ? "color: #b00020; font-weight: bold" : "color: #1b5e20");
}

void VerificationPanel::clear(const QString& why) {
  table_->setRowCount(0);
  summary_->setText(why);
  summary_->setStyleSheet(QString());
}

int VerificationPanel::row_of(const QString& id) const {
  for (int row = 0; row < table_->rowCount(); ++row) {
    if (table_->item(row, kQuantity)->text().startsWith(id + " (")) return row;
  }
  return -1;
}

}  // namespace decotune::gui
