#include "rule_panel.hpp"

#include <QCheckBox>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QTableWidget>
#include <QVBoxLayout>
#include <algorithm>
#include <string>
#include <vector>

#include "read_only_table.hpp"

namespace decotune::gui {
namespace {

QString q(std::string_view s) {
  return QString::fromUtf8(s.data(), static_cast<qsizetype>(s.size()));
}

QString number(double v) { return QString::number(v, 'g', 5); }

const QColor kErrorFill(255, 205, 205);
const QColor kWarningFill(255, 236, 179);

}  // namespace

RulePanel::RulePanel(QWidget* parent) : QWidget(parent) {
  summary_ = new QLabel(tr("No results yet"));
  summary_->setObjectName("rule_summary");
  channel_filter_ = new QComboBox;
  channel_filter_->setObjectName("rule_channel_filter");
  channel_filter_->addItem(tr("All channels"), -1);
  for (Channel c : kAllChannels) channel_filter_->addItem(q(to_string(c)), static_cast<int>(c));
  failures_only_ = new QCheckBox(tr("Failures only"));
  failures_only_->setObjectName("rule_failures_only");

  table_ =
      make_read_only_table("rule_table", {tr("Verdict"), tr("Severity"), tr("Rule"), tr("Channel"),
                                          tr("Value"), tr("Must be"), tr("Equation"), tr("Hint")});

  auto* top = new QHBoxLayout;
  top->addWidget(summary_, 1);
  top->addWidget(new QLabel(tr("Show:")));
  top->addWidget(channel_filter_);
  top->addWidget(failures_only_);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  layout->addLayout(top);
  layout->addWidget(table_);

  connect(table_, &QTableWidget::activated, this, [this](const QModelIndex& index) {
    const QString name = table_->item(index.row(), kChannel)->text();
    if (auto c = parse_channel(name.toStdString())) emit channel_activated(*c);
  });
  connect(channel_filter_, &QComboBox::currentIndexChanged, this, &RulePanel::refill);
  connect(failures_only_, &QCheckBox::toggled, this, &RulePanel::refill);
}

void RulePanel::show_report(const analysis::CheckReport& report, bool without_simulation) {
  report_ = report;
  without_simulation_ = without_simulation;
  refill();
}

void RulePanel::refill() {
  table_->setRowCount(0);
  if (!report_) return;
  const int only_channel = channel_filter_->currentData().toInt();
  int errors = 0, warnings = 0;
  for (const analysis::Rule& rule : report_->rules) {
    if (!rule.passed) ++(rule.severity == analysis::Severity::kError ? errors : warnings);
  }
  // Failing errors first, then failing warnings, then what passes, each in the library's order.
  std::vector<const analysis::Rule*> order;
  for (const analysis::Rule& rule : report_->rules) order.push_back(&rule);
  auto rank = [](const analysis::Rule* r) {
    return r->passed ? 2 : (r->severity == analysis::Severity::kError ? 0 : 1);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](const auto* a, const auto* b) { return rank(a) < rank(b); });
  for (const analysis::Rule* ordered : order) {
    const analysis::Rule& rule = *ordered;
    if (only_channel >= 0 && static_cast<int>(rule.channel) != only_channel) continue;
    if (failures_only_->isChecked() && rule.passed) continue;
    const int row = table_->rowCount();
    table_->insertRow(row);
    const QString cells[kCount] = {
        rule.passed ? tr("pass") : tr("FAIL"),
        q(analysis::to_string(rule.severity)),
        q(rule.id),
        q(to_string(rule.channel)),
        number(rule.value),
        q(rule.relation) + " " + number(rule.threshold),
        q(rule.equation),
        rule.passed ? QString() : q(rule.hint),
    };
    for (int c = 0; c < kCount; ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      if (c == kEquation || c == kHint) item->setToolTip(cells[c]);
      if (!rule.passed) {
        item->setBackground(rule.severity == analysis::Severity::kError ? kErrorFill
                                                                        : kWarningFill);
        if (c == kVerdict) {
          QFont bold = item->font();
          bold.setBold(true);
          item->setFont(bold);
        }
      }
      table_->setItem(row, c, item);
    }
  }
  table_->resizeColumnsToContents();
  QString text;
  if (errors == 0 && warnings == 0) {
    text = tr("All %1 rules pass").arg(report_->rules.size());
  } else {
    text = tr("%1 error rule(s) and %2 warning rule(s) fail, of %3")
               .arg(errors)
               .arg(warnings)
               .arg(report_->rules.size());
  }
  if (errors > 0) text += tr(": the estimator is undefined or unstable");
  if (without_simulation_) text += tr(" (rules of the set as entered; it could not be simulated)");
  summary_->setText(text);
  summary_->setStyleSheet(errors > 0 ? "color: #b00020; font-weight: bold"
                                     : (warnings > 0 ? "color: #8a5a00" : "color: #1b5e20"));
}

int RulePanel::row_of(std::string_view id, Channel channel) const {
  const QString want_id = q(id), want_channel = q(to_string(channel));
  for (int row = 0; row < table_->rowCount(); ++row) {
    if (table_->item(row, kId)->text() == want_id &&
        table_->item(row, kChannel)->text() == want_channel) {
      return row;
    }
  }
  return -1;
}

QString RulePanel::verdict_text(std::string_view id, Channel channel) const {
  const int row = row_of(id, channel);
  return row < 0 ? QString() : table_->item(row, kVerdict)->text();
}

}  // namespace decotune::gui
