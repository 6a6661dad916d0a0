#pragma once
// The recently opened and saved preset files, kept in QSettings ("recent_files", newest first,
// at most max_entries()) and offered in a menu. Files that no longer exist are left out.
#include <QObject>
#include <QString>
#include <QStringList>

class QMenu;

namespace decotune::gui {

class RecentFiles : public QObject {
  Q_OBJECT

 public:
  /// Fills `menu` (which it then owns the entries of) from the settings.
  explicit RecentFiles(QMenu* menu, QObject* parent = nullptr);

  /// Puts `path` (made absolute) first and saves the list.
  void add(const QString& path);
  QStringList files() const;
  static int max_entries() noexcept { return 8; }

 signals:
  void open_requested(const QString& path);

 private:
  void rebuild();

  QMenu* menu_;
};

}  // namespace decotune::gui
