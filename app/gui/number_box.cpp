#include "number_box.hpp"

#include <QLineEdit>
#include <QRegularExpression>
#include <QStyle>
#include <QStyleOptionSpinBox>
#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace decotune::gui {
namespace {

/// A number as a double's text can be written: sign, digits, point, exponent.
const QRegularExpression& number_syntax() {
  static const QRegularExpression re(R"(^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$)");
  return re;
}

/// A prefix of number_syntax(), while it is being typed.
const QRegularExpression& number_prefix() {
  static const QRegularExpression re(R"(^[+-]?(\d*\.?\d*)([eE][+-]?\d*)?$)");
  return re;
}

/// One adaptive step from `value` up (direction > 0) or down: a power of ten below the value's
/// leading digit, one more below when stepping towards zero from a power of ten (1 -> 0.99).
double step_from(double value, int direction) {
  const double magnitude = std::abs(value);
  if (!(magnitude > 0.0) || !std::isfinite(magnitude)) return value + direction * 0.01;
  double decade = std::floor(std::log10(magnitude));
  const bool towards_zero = (direction > 0) == (value < 0.0);
  if (towards_zero && std::abs(magnitude - std::pow(10.0, decade)) <= 1e-12 * magnitude) {
    decade -= 1.0;
  }
  const double next = value + direction * std::pow(10.0, decade - 1.0);
  return QString::number(next, 'g', 12).toDouble();  // no binary residue (0.51, not 0.51000001)
}

}  // namespace

NumberBox::NumberBox(QWidget* parent) : QAbstractSpinBox(parent) {
  setKeyboardTracking(false);
  setAccelerated(true);
  connect(this, &QAbstractSpinBox::editingFinished, this, &NumberBox::commit_text);
  show_value();
}

QString NumberBox::text_of(double value) { return QString::number(value, 'g', 6); }

bool NumberBox::parse(const QString& text, double* value, QString* why) {
  const QString t = text.trimmed();
  bool ok = false;
  const double v = t.toDouble(&ok);
  if (ok && std::isfinite(v)) {
    *value = v;
    return true;
  }
  *why = number_syntax().match(t).hasMatch()
             ? QStringLiteral(
                   "not a number a double can hold (0, or a magnitude from 2.2e-308 "
                   "to 1.8e308)")
             : QStringLiteral("not a number");
  return false;
}

QValidator::State NumberBox::validate(QString& text, int&) const {
  const QString t = text.trimmed();
  double v = 0.0;
  QString why;
  if (parse(t, &v, &why)) return QValidator::Acceptable;
  // What could still become a number may be typed; on Return it is taken or refused with why.
  return number_prefix().match(t).hasMatch() ? QValidator::Intermediate : QValidator::Invalid;
}

void NumberBox::fixup(QString&) const {
  // Nothing is corrected silently: commit_text() takes the text or says why not.
}

void NumberBox::setValue(double value) {
  const bool changed = !(value == value_) || std::signbit(value) != std::signbit(value_);
  value_ = value;
  show_value();
  if (changed) emit valueChanged(value_);
}

void NumberBox::commit_text() {
  const QString text = lineEdit()->text().trimmed();
  // The value as shown: no edit (the text has six digits, the value may have more).
  if (text == text_of(value_)) return;
  double v = 0.0;
  QString why;
  if (!parse(text, &v, &why)) {
    show_value();
    emit text_refused(text, why);
    return;
  }
  setValue(v);
}

void NumberBox::show_value() { lineEdit()->setText(text_of(value_)); }

void NumberBox::stepBy(int steps) {
  double v = value_;
  const int direction = steps > 0 ? 1 : -1;
  for (int i = 0; i < std::min(std::abs(steps), 1000); ++i) v = step_from(v, direction);
  setValue(v);
  selectAll();
}

QAbstractSpinBox::StepEnabled NumberBox::stepEnabled() const {
  return isReadOnly() ? StepNone : (StepUpEnabled | StepDownEnabled);
}

QSize NumberBox::sizeHint() const {
  ensurePolished();
  const int width = fontMetrics().horizontalAdvance(QStringLiteral("-0.000123457 ")) + 2;
  QStyleOptionSpinBox option;
  initStyleOption(&option);
  return style()->sizeFromContents(QStyle::CT_SpinBox, &option,
                                   QSize(width, lineEdit()->sizeHint().height()), this);
}

QSize NumberBox::minimumSizeHint() const { return sizeHint(); }

}  // namespace decotune::gui
