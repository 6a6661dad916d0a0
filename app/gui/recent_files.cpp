#include "recent_files.hpp"

#include <QAction>
#include <QDir>
#include <QFileInfo>
#include <QMenu>
#include <QSettings>

namespace decotune::gui {
namespace {
constexpr auto kKey = "recent_files";
}

RecentFiles::RecentFiles(QMenu* menu, QObject* parent) : QObject(parent), menu_(menu) { rebuild(); }

QStringList RecentFiles::files() const {
  QStringList existing;
  for (const QString& f : QSettings().value(kKey).toStringList()) {
    if (QFileInfo(f).isFile()) existing << f;
  }
  return existing;
}

void RecentFiles::add(const QString& path) {
  const QString absolute = QDir::cleanPath(QFileInfo(path).absoluteFilePath());
  QStringList list = files();
  list.removeAll(absolute);
  list.prepend(absolute);
  while (list.size() > max_entries()) list.removeLast();
  QSettings().setValue(kKey, list);
  rebuild();
}

void RecentFiles::rebuild() {
  menu_->clear();
  const QStringList list = files();
  for (int i = 0; i < list.size(); ++i) {
    const QString& path = list[i];
    QAction* a = menu_->addAction(QString("&%1 %2").arg(i + 1).arg(QFileInfo(path).fileName()));
    a->setToolTip(path);
    a->setStatusTip(path);
    connect(a, &QAction::triggered, this, [this, path] { emit open_requested(path); });
  }
  menu_->setEnabled(!list.isEmpty());
}

}  // namespace decotune::gui
