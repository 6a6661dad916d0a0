#pragma once
// The window's read-only result tables (rules, predicted against measured): whole rows selected,
// no row numbers, compact rows, the last column stretched, no word wrap.
#include <QHeaderView>
#include <QStringList>
#include <QTableWidget>

namespace decotune::gui {

inline QTableWidget* make_read_only_table(const char* object_name, const QStringList& headers) {
  auto* table = new QTableWidget(0, static_cast<int>(headers.size()));
  table->setObjectName(object_name);
  table->setHorizontalHeaderLabels(headers);
  table->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table->setSelectionBehavior(QAbstractItemView::SelectRows);
  table->verticalHeader()->setVisible(false);
  table->verticalHeader()->setDefaultSectionSize(20);
  table->horizontalHeader()->setStretchLastSection(true);
  table->setWordWrap(false);
  return table;
}

}  // namespace decotune::gui
