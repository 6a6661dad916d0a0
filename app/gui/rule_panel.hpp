#pragma once
// The rules of `decotune check` for the current set, live: one row per rule of every channel
// with its verdict, severity, id, channel, value, the relation and threshold it is held to, the
// equation it comes from and the hint. Failing errors and failing warnings are highlighted
// differently and listed first; a filter shows one channel or the failures only. Activating a
// row asks for its channel to be edited.
#include <QWidget>
#include <optional>
#include <string_view>

#include "decotune/analysis/rules.hpp"

class QCheckBox;
class QComboBox;
class QLabel;
class QTableWidget;

namespace decotune::gui {

class RulePanel : public QWidget {
  Q_OBJECT

 public:
  enum Column { kVerdict, kSeverity, kId, kChannel, kValue, kThreshold, kEquation, kHint, kCount };

  explicit RulePanel(QWidget* parent = nullptr);

  /// Shows `report`; `without_simulation` says the set could not be simulated and only its
  /// rules were checked.
  void show_report(const analysis::CheckReport& report, bool without_simulation = false);
  const std::optional<analysis::CheckReport>& report() const noexcept { return report_; }

  /// The table row of rule `id` on `channel`, or -1 when it is not shown.
  int row_of(std::string_view id, Channel channel) const;
  /// The verdict cell's text of that row ("pass" or "FAIL"), or "" when it is not shown.
  QString verdict_text(std::string_view id, Channel channel) const;
  QTableWidget* table() const noexcept { return table_; }
  QLabel* summary() const noexcept { return summary_; }

 signals:
  /// A rule's row was activated (double-click or Enter): its channel, to edit it.
  void channel_activated(decotune::Channel channel);

 private:
  void refill();

  QLabel* summary_;
  QComboBox* channel_filter_;
  QCheckBox* failures_only_;
  QTableWidget* table_;
  std::optional<analysis::CheckReport> report_;
  bool without_simulation_{false};
};

}  // namespace decotune::gui
