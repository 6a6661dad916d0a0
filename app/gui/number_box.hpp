#pragma once
// A spin box for any double, as the parameter editor needs it: gains span many decades and the
// engine, not the box, decides what is acceptable. Unlike QDoubleSpinBox it has no range and
// rounds to no number of decimals: the value is held as given and shown in %g form with six
// significant digits (1e-17, 30, 0.833333). Typed text is taken on Return or when the box loses
// focus; text that is not a finite double (1e400, 1e-400, "1e") is not taken: text_refused()
// says why and the last value comes back. The arrows step by a power of ten below the value
// (1100 -> 1200, 0.5 -> 0.51), as QDoubleSpinBox's adaptive step does.
#include <QAbstractSpinBox>
#include <QString>

namespace decotune::gui {

class NumberBox : public QAbstractSpinBox {
  Q_OBJECT

 public:
  explicit NumberBox(QWidget* parent = nullptr);

  double value() const noexcept { return value_; }
  /// Shows `value`; emits valueChanged() when it differs from the last one.
  void setValue(double value);

  /// The text of a value: %g with six significant digits.
  static QString text_of(double value);
  /// The value of a text when it is a finite double; the reason why not otherwise.
  static bool parse(const QString& text, double* value, QString* why);

  QValidator::State validate(QString& text, int& pos) const override;
  void fixup(QString& text) const override;
  void stepBy(int steps) override;
  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

 signals:
  void valueChanged(double value);
  /// Typed `text` was not taken, because of `why`.
  void text_refused(const QString& text, const QString& why);

 protected:
  StepEnabled stepEnabled() const override;

 private:
  void commit_text();
  void show_value();

  double value_{0.0};
};

}  // namespace decotune::gui
