#include "decotune/qt/figure_view.hpp"

#include <qcustomplot.h>

#include <QApplication>
#include <QBuffer>
#include <QByteArray>
#include <QFontMetrics>
#include <QImage>
#include <QPageLayout>
#include <QPageSize>
#include <QPdfWriter>
#include <QPixmap>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "decotune/presets/atomic_file.hpp"

namespace decotune::qt {

namespace {

using workbench::Curve;
using workbench::CurveStyle;
using workbench::Figure;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Colour-blind-safe qualitative palette (Okabe and Ito), darkest first, without the yellow
// that vanishes on white. A curve and its compared twin share an entry.
const std::array<QColor, 7> kPalette{
    QColor(0, 114, 178),  QColor(213, 94, 0),  QColor(0, 158, 115), QColor(204, 121, 167),
    QColor(86, 180, 233), QColor(230, 159, 0), QColor(60, 60, 60)};

// Curves are 1 px on screen: Qt's raster engine strokes those on its fast path, wider pens go
// through the general stroker at about ten times the cost (docs/performance.md). Files, drawn
// once, get the heavier line that reads better in documents.
constexpr double kLineWidth = 1.0;      // px
constexpr double kFileLineWidth = 1.5;  // px (PNG) or pt (PDF)
constexpr int kLegendIconWidth = 28;
constexpr int kLegendItemPadding = 24;  // icon-text gap, margins and room between columns (px)

// Marks the title element draw_figure puts above the axis rect, so that a plot is laid out once
// and redrawn many times (the window redraws on every edit).
const char* const kTitleName = "decotune-figure-title";

QFont font_of_size(double point_size, bool bold = false) {
  QFont f = QApplication::font();
  f.setPointSizeF(point_size);
  f.setBold(bold);
  return f;
}

void style_axis(QCPAxis* axis) {
  const QColor ink(40, 40, 40);
  axis->setLabelFont(font_of_size(10));
  axis->setTickLabelFont(font_of_size(9));
  axis->setLabelColor(ink);
  axis->setTickLabelColor(ink);
  axis->setBasePen(QPen(ink, 1));
  axis->setTickPen(QPen(ink, 1));
  axis->setSubTickPen(QPen(ink, 1));
  axis->setTickLengthIn(0);
  axis->setTickLengthOut(5);
  axis->setSubTickLengthIn(0);
  axis->setSubTickLengthOut(3);
  axis->grid()->setPen(QPen(QColor(215, 215, 215), 1, Qt::SolidLine));
  axis->grid()->setSubGridPen(QPen(QColor(238, 238, 238), 1, Qt::SolidLine));
  axis->grid()->setZeroLinePen(QPen(QColor(170, 170, 170), 1, Qt::SolidLine));
}

/// The title element, after laying the plot out on first use: title above the axis rect, the
/// legend below it (outside the data, so it never hides a curve), a frame around the axis rect,
/// fonts and grid.
QCPTextElement* prepare_layout(QCustomPlot& plot) {
  QCPLayoutGrid* layout = plot.plotLayout();
  if (layout->rowCount() > 0 && layout->columnCount() > 0) {
    if (auto* title = qobject_cast<QCPTextElement*>(layout->element(0, 0));
        title != nullptr && title->objectName() == kTitleName) {
      return title;
    }
  }

  plot.setBackground(Qt::white);
  QCPAxisRect* rect = plot.axisRect();
  rect->setupFullAxesBox(true);
  for (QCPAxis* axis : {plot.xAxis, plot.yAxis}) style_axis(axis);
  for (QCPAxis* axis : {plot.xAxis2, plot.yAxis2}) {
    axis->setBasePen(QPen(QColor(40, 40, 40), 1));
    axis->setTicks(false);
    axis->setTickLabels(false);
  }

  layout->insertRow(0);
  auto* title = new QCPTextElement(&plot, QString(), font_of_size(11, true));
  title->setObjectName(kTitleName);
  title->setTextColor(QColor(20, 20, 20));
  layout->addElement(0, 0, title);

  // The legend row: the legend at its natural width, centred between two stretching spacers.
  rect->insetLayout()->take(plot.legend);
  auto* legend_row = new QCPLayoutGrid;
  layout->addElement(2, 0, legend_row);
  legend_row->addElement(0, 0, new QCPLayoutElement(&plot));
  legend_row->addElement(0, 1, plot.legend);
  legend_row->addElement(0, 2, new QCPLayoutElement(&plot));
  legend_row->setColumnStretchFactor(1, 0.001);
  legend_row->setMargins(QMargins(0, 0, 0, 0));
  layout->setRowStretchFactor(0, 0.001);
  layout->setRowStretchFactor(2, 0.001);
  layout->setRowSpacing(2);
  plot.legend->setVisible(true);
  plot.legend->setFont(font_of_size(9));
  plot.legend->setTextColor(QColor(40, 40, 40));
  plot.legend->setBorderPen(Qt::NoPen);
  plot.legend->setBrush(Qt::NoBrush);
  plot.legend->setIconSize(kLegendIconWidth, 12);
  plot.legend->setMargins(QMargins(4, 0, 4, 6));
  plot.legend->setColumnSpacing(18);
  plot.legend->setFillOrder(QCPLayoutGrid::foColumnsFirst, false);
  plot.setAutoAddPlottableToLegend(false);  // fill_legend chooses the entries
  return title;
}

/// `label` without a trailing " (tag)", as workbench::overlay appends it.
std::string without_tag(const std::string& label) {
  if (label.size() < 4 || label.back() != ')') return label;
  const std::size_t open = label.rfind(" (");
  return open == std::string::npos ? label : label.substr(0, open);
}

/// A palette index per curve: primary curves in order; a compared curve takes its primary
/// twin's, the primary curve whose label it carries (tags stripped), or else the one at the
/// same place among the compared curves.
std::vector<std::size_t> colour_indices(const std::vector<Curve>& curves) {
  std::vector<std::size_t> index(curves.size(), 0);
  std::vector<std::size_t> primary;
  for (std::size_t i = 0; i < curves.size(); ++i) {
    if (!curves[i].compared) {
      index[i] = primary.size() % kPalette.size();
      primary.push_back(i);
    }
  }
  std::size_t next_compared = 0;
  std::size_t unmatched = primary.size();
  for (std::size_t i = 0; i < curves.size(); ++i) {
    if (!curves[i].compared) continue;
    const std::string base = without_tag(curves[i].label);
    const auto twin = std::find_if(primary.begin(), primary.end(), [&](std::size_t p) {
      return curves[p].label == base || without_tag(curves[p].label) == base;
    });
    if (twin != primary.end()) {
      index[i] = index[*twin];
    } else if (next_compared < primary.size()) {
      index[i] = index[primary[next_compared]];
    } else {
      index[i] = unmatched++ % kPalette.size();
    }
    ++next_compared;
  }
  return index;
}

/// Whether a value can be drawn on an axis of the given scale.
bool drawable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

/// The lowest and highest drawable value, or nullopt when there is none.
struct Extent {
  double lo{std::numeric_limits<double>::infinity()};
  double hi{-std::numeric_limits<double>::infinity()};
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return !(lo <= hi); }
};

/// The range an axis shows for data spanning `e`, with `pad` of the span either side (in
/// decades on a log axis). A log axis shows at least one whole decade, so it has decade ticks.
QCPRange fitted_range(Extent e, bool log, double pad) {
  if (e.empty()) return log ? QCPRange(1.0, 10.0) : QCPRange(0.0, 1.0);
  if (log) {
    double lo = std::log10(e.lo);
    double hi = std::log10(e.hi);
    const double span = hi - lo;
    lo -= pad * span;
    hi += pad * span;
    if (std::floor(hi) - std::ceil(lo) < 1.0) {
      // Fewer than two decade ticks inside: the enclosing decades, with data that sits on a
      // decade (a tolerance of 0.01) kept off the frame.
      lo = std::floor(lo - 0.05);
      hi = std::max(std::ceil(hi + 0.05), lo + 1.0);
    }
    return {std::pow(10.0, lo), std::pow(10.0, hi)};
  }
  const double span = e.hi - e.lo;
  if (!(span > 0.0)) {
    const double half = e.lo != 0.0 ? 0.05 * std::abs(e.lo) : 0.5;
    return {e.lo - half, e.hi + half};
  }
  return {e.lo - pad * span, e.hi + pad * span};
}

/// Major ticks on a log axis of `length_px` showing `range`: every decade while the labels
/// have room (then sub-ticks at 2..9 times each decade), else every n-th decade without
/// sub-ticks (linear sub-ticks over several decades would bunch up at each interval's end).
void set_log_ticks(QCPAxisTickerLog& ticker, const QCPRange& range, int length_px) {
  constexpr int kLabelSpacingPx = 48;
  const double decades = std::log10(range.upper / range.lower);
  const int fit = std::max(2, length_px / kLabelSpacingPx);
  const int step = std::max(1, static_cast<int>(std::ceil(decades / fit)));
  ticker.setTickCount(std::max(1, static_cast<int>(std::floor(decades / step))));
  ticker.setSubTickCount(step == 1 ? 8 : 0);
}

/// Linear or log-10 scale with its ticker; the frame's twin axis follows the scale.
void set_scale(QCPAxis* axis, QCPAxis* twin, bool log) {
  if (log) {
    auto ticker = QSharedPointer<QCPAxisTickerLog>::create();
    ticker->setLogBase(10.0);
    axis->setTicker(ticker);
    axis->setScaleType(QCPAxis::stLogarithmic);
    axis->setNumberFormat("eb");  // 10 with a superscript exponent
    axis->setNumberPrecision(0);
  } else {
    axis->setTicker(QSharedPointer<QCPAxisTicker>::create());
    axis->setScaleType(QCPAxis::stLinear);
    axis->setNumberFormat("gb");
    axis->setNumberPrecision(6);
  }
  axis->grid()->setSubGridVisible(log);
  twin->setScaleType(axis->scaleType());
}

/// Sets the range and, on a log axis, the decade ticks that suit it.
void set_range(QCPAxis* axis, const QCPRange& range, int length_px) {
  axis->setRange(range);
  if (auto* log = dynamic_cast<QCPAxisTickerLog*>(axis->ticker().data())) {
    set_log_ticks(*log, range, length_px);
  }
}

/// `text` broken at spaces into lines no wider than `width_px` (at most three; the last one
/// elided if the text needs more), so that a long title fits a small plot.
QString wrapped(const QString& text, const QFont& font, int width_px) {
  constexpr int kMaxLines = 3;
  const QFontMetrics metrics(font);
  if (width_px <= 0 || metrics.horizontalAdvance(text) <= width_px) return text;
  const QStringList words = text.split(' ', Qt::SkipEmptyParts);
  QStringList lines;
  qsizetype start = 0;  // the first word of the line being filled
  for (qsizetype i = 1; i < words.size() && lines.size() < kMaxLines - 1; ++i) {
    if (metrics.horizontalAdvance(words.mid(start, i + 1 - start).join(' ')) > width_px) {
      lines.push_back(words.mid(start, i - start).join(' '));
      start = i;
    }
  }
  lines.push_back(metrics.elidedText(words.mid(start).join(' '), Qt::ElideRight, width_px));
  return lines.join('\n');
}

QCPScatterStyle dot_style(const QColor& colour, bool compared) {
  // A compared set's points are hollow: dashes mean nothing on a dot.
  return compared ? QCPScatterStyle(QCPScatterStyle::ssCircle, QPen(colour, 1.2), Qt::white, 6.0)
                  : QCPScatterStyle(QCPScatterStyle::ssDisc, QPen(colour, 1.0), colour, 5.0);
}

/// A legend entry that stands for no one graph: a line (and marker) sample and a text. The
/// compact legend of an overlay uses it for each quantity's colour and each set's line style.
class KeyItem : public QCPAbstractLegendItem {
 public:
  KeyItem(QCPLegend* legend, QString text, QPen pen, QCPScatterStyle scatter = {})
      : QCPAbstractLegendItem(legend),
        text_(std::move(text)),
        pen_(std::move(pen)),
        scatter_(std::move(scatter)) {}

 protected:
  // As QCPPlottableLegendItem lays out and draws its icon and text.
  void draw(QCPPainter* painter) override {
    const QSize icon = mParentLegend->iconSize();
    painter->setFont(mFont);
    painter->setPen(QPen(mTextColor));
    const QRect text =
        painter->fontMetrics().boundingRect(0, 0, 0, icon.height(), Qt::TextDontClip, text_);
    painter->drawText(mRect.x() + icon.width() + mParentLegend->iconTextPadding(), mRect.y(),
                      text.width(), std::max(text.height(), icon.height()), Qt::TextDontClip,
                      text_);
    const QRectF box(mRect.topLeft(), icon);
    painter->save();
    painter->setClipRect(box, Qt::IntersectClip);
    painter->setAntialiasing(true);
    if (pen_.style() != Qt::NoPen) {
      painter->setPen(pen_);
      // Past the right edge, or a dashed pen's last dash goes missing (as QCPGraph does).
      painter->drawLine(QLineF(box.left(), box.center().y(), box.right() + 5, box.center().y()));
    }
    if (!scatter_.isNone()) {
      scatter_.applyTo(painter, pen_);
      scatter_.drawShape(painter, box.center());
    }
    painter->restore();
  }
  QSize minimumOuterSizeHint() const override {
    const QSize icon = mParentLegend->iconSize();
    const QRect text =
        QFontMetrics(mFont).boundingRect(0, 0, 0, icon.height(), Qt::TextDontClip, text_);
    return {icon.width() + mParentLegend->iconTextPadding() + text.width() + mMargins.left() +
                mMargins.right(),
            std::max(text.height(), icon.height()) + mMargins.top() + mMargins.bottom()};
  }

 private:
  QString text_;
  QPen pen_;
  QCPScatterStyle scatter_;
};

/// The tag overlay() put at the end of `label` ("paper" of "corrector (paper)"), or "".
std::string tag_of(const std::string& label) {
  const std::string base = without_tag(label);
  return base.size() == label.size()
             ? std::string()
             : label.substr(base.size() + 2, label.size() - base.size() - 3);
}

/// Fills the legend below the plot with as many columns as fit its width. Without a compared
/// set: one entry per graph. With one, each compared entry under its primary twin when the
/// primaries fit side by side; else the compact form: one entry per quantity in its colour
/// (the tag dropped), and one per set showing its line style.
void fill_legend(QCustomPlot& plot, const Figure& figure, const std::vector<QCPGraph*>& graphs) {
  QCPLegend& legend = *plot.legend;
  const QFontMetrics metrics(legend.font());
  const int available = std::max(1, plot.width() - 20);
  const auto columns_for = [&](const std::vector<QString>& texts, std::size_t wanted) {
    int widest = 0;
    for (const QString& t : texts) widest = std::max(widest, metrics.horizontalAdvance(t));
    const int fit = std::max(1, available / (widest + kLegendIconWidth + kLegendItemPadding));
    return std::clamp(static_cast<int>(wanted), 1, fit);
  };

  std::vector<std::size_t> primary, compared;
  std::vector<QString> labels;
  for (std::size_t k = 0; k < figure.curves.size(); ++k) {
    (figure.curves[k].compared ? compared : primary).push_back(k);
    labels.push_back(QString::fromStdString(figure.curves[k].label));
  }
  if (compared.empty() ||
      (compared.size() == primary.size() &&
       columns_for(labels, primary.size()) == static_cast<int>(primary.size()))) {
    legend.setWrap(compared.empty() ? columns_for(labels, labels.size())
                                    : static_cast<int>(primary.size()));
    for (QCPGraph* g : graphs) g->addToLegend();
    return;
  }

  // The primaries' common tag, if overlay() gave them one: only then is it theirs to drop.
  std::string primary_tag =
      primary.empty() ? std::string() : tag_of(figure.curves[primary[0]].label);
  for (std::size_t k : primary) {
    if (tag_of(figure.curves[k].label) != primary_tag) primary_tag.clear();
  }
  std::vector<QString> texts;
  for (std::size_t k : primary) {
    const std::string& label = figure.curves[k].label;
    texts.push_back(QString::fromStdString(primary_tag.empty() ? label : without_tag(label)));
  }
  texts.push_back(QString::fromStdString(primary_tag.empty() ? "current set" : primary_tag));
  texts.push_back(QString::fromStdString(tag_of(figure.curves[compared.front()].label)));
  legend.setWrap(columns_for(texts, texts.size()));
  for (std::size_t i = 0; i < primary.size(); ++i) {
    const QCPGraph* g = graphs[primary[i]];
    const QPen pen = g->lineStyle() == QCPGraph::lsNone ? QPen(Qt::NoPen) : g->pen();
    legend.addItem(new KeyItem(&legend, texts[i], pen, g->scatterStyle()));
  }
  const QColor grey(90, 90, 90);
  const double width = graphs.front()->pen().widthF();
  legend.addItem(new KeyItem(&legend, texts[texts.size() - 2], QPen(grey, width, Qt::SolidLine)));
  legend.addItem(new KeyItem(&legend, texts.back(), QPen(grey, width, Qt::DashLine)));
}

/// draw_figure with curves `line_width` wide.
void draw(QCustomPlot& plot, const workbench::Figure& figure, double line_width) {
  QCPTextElement* title = prepare_layout(plot);
  plot.clearPlottables();
  plot.clearItems();
  plot.legend->clearItems();

  title->setText(wrapped(QString::fromStdString(figure.title), title->font(), plot.width() - 16));
  plot.xAxis->setLabel(QString::fromStdString(figure.x_label));
  plot.yAxis->setLabel(QString::fromStdString(figure.y_label));
  set_scale(plot.xAxis, plot.xAxis2, figure.log_x);
  set_scale(plot.yAxis, plot.yAxis2, figure.log_y);

  const std::vector<std::size_t> colours = colour_indices(figure.curves);
  std::vector<QCPGraph*> graphs;
  Extent x_extent, y_extent;
  for (std::size_t k = 0; k < figure.curves.size(); ++k) {
    const Curve& curve = figure.curves[k];
    const std::size_t n = std::min(curve.x.size(), curve.y.size());
    // What cannot be drawn (NaN, infinities, values <= 0 on a log axis) becomes a gap. A point
    // without a key keeps the previous key, so the data stay sorted and the gap stays in place.
    QVector<QCPGraphData> data;
    data.reserve(static_cast<qsizetype>(n));
    bool sorted = true;
    double last_key = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      const bool key_ok = drawable(curve.x[i], figure.log_x);
      const bool value_ok = key_ok && drawable(curve.y[i], figure.log_y);
      const double key = key_ok ? curve.x[i] : last_key;
      if (!std::isfinite(key)) continue;  // nothing drawable before it: no gap to keep
      if (key < last_key) sorted = false;
      last_key = key;
      data.append(QCPGraphData(key, value_ok ? curve.y[i] : kNaN));
      if (value_ok) {
        x_extent.add(key);
        y_extent.add(curve.y[i]);
      }
    }

    QCPGraph* graph = plot.addGraph(plot.xAxis, plot.yAxis);
    graphs.push_back(graph);
    graph->setName(QString::fromStdString(curve.label));
    graph->data()->set(data, sorted);
    const QColor colour = kPalette[colours[k]];
    QPen pen(colour, line_width, curve.compared ? Qt::DashLine : Qt::SolidLine);
    pen.setCapStyle(Qt::FlatCap);
    pen.setJoinStyle(Qt::RoundJoin);
    graph->setPen(pen);
    switch (curve.style) {
      case CurveStyle::kLine:
        graph->setLineStyle(QCPGraph::lsLine);
        break;
      case CurveStyle::kSteps:
        graph->setLineStyle(QCPGraph::lsStepLeft);  // a held reading: its value until the next
        break;
      case CurveStyle::kDots:
        graph->setLineStyle(QCPGraph::lsNone);
        graph->setScatterStyle(dot_style(colour, curve.compared));
        break;
    }
  }
  fill_legend(plot, figure, graphs);

  // Time starts at the left edge; dots, and points on a log axis, get room so that none sits
  // half outside the frame.
  const bool dots = std::any_of(figure.curves.begin(), figure.curves.end(),
                                [](const Curve& c) { return c.style == CurveStyle::kDots; });
  const double x_pad = figure.log_x || dots ? 0.02 : 0.0;
  // Axis lengths before the layout has run: the plot less the room for labels and legend.
  set_range(plot.xAxis, fitted_range(x_extent, figure.log_x, x_pad), plot.width() - 90);
  set_range(plot.yAxis, fitted_range(y_extent, figure.log_y, 0.05), plot.height() - 110);

  if (x_extent.empty()) {
    auto* note = new QCPItemText(&plot);
    note->setClipToAxisRect(true);
    note->position->setType(QCPItemPosition::ptAxisRectRatio);
    note->position->setCoords(0.5, 0.5);
    note->setFont(font_of_size(10));
    note->setColor(QColor(120, 120, 120));
    note->setText(figure.curves.empty() ? "not computed" : "no drawable data");
  }
  plot.replot();
}

}  // namespace

void draw_figure(QCustomPlot& plot, const workbench::Figure& figure) {
  draw(plot, figure, kLineWidth);
}

void save_figure(const workbench::Figure& figure, const std::filesystem::path& path,
                 ImageFormat format, int width, int height) {
  if (qobject_cast<QApplication*>(QCoreApplication::instance()) == nullptr) {
    throw std::logic_error("save_figure: needs a QApplication");
  }
  if (width < 1 || height < 1) {
    throw std::invalid_argument("save_figure: expected a positive width and height, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }

  QCustomPlot plot;
  plot.resize(width, height);
  draw(plot, figure, kFileLineWidth);

  // Rendered into memory, then written through AtomicFile (a temporary file beside the target,
  // synced and renamed), so a failure leaves neither a partial file nor a stray temporary one.
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  bool rendered = false;
  if (format == ImageFormat::kPng) {
    rendered = plot.toPixmap(width, height, 1.0).toImage().save(&buffer, "PNG");
  } else {
    QPdfWriter writer(&buffer);
    // Fonts are sized against the writer's resolution: the screen's, as in the window and the
    // PNG, so that text keeps its size relative to the plot (QCustomPlot::savePdf does the same).
    writer.setResolution(plot.logicalDpiX());
    writer.setCreator("decotune");
    writer.setTitle(QString::fromStdString(figure.title));
    writer.setPageLayout(QPageLayout(
        QPageSize(QSizeF(width, height), QPageSize::Point, QString(), QPageSize::ExactMatch),
        QPageLayout::Portrait, QMarginsF(0, 0, 0, 0)));
    QCPPainter painter;
    if (painter.begin(&writer)) {
      painter.setMode(QCPPainter::pmVectorized);
      painter.setMode(QCPPainter::pmNoCaching);
      painter.setWindow(0, 0, width, height);  // one plot pixel to one point
      plot.toPainter(&painter, width, height);
      rendered = painter.end();
    }
  }
  buffer.close();
  if (!rendered || bytes.isEmpty()) {
    throw std::runtime_error("cannot write '" + path.string() + "': rendering the figure '" +
                             figure.id + "' failed");
  }
  presets::AtomicFile file(path);
  file.stream().write(bytes.constData(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

void choose_platform() {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM") && qEnvironmentVariableIsEmpty("DISPLAY") &&
      qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY")) {
    qputenv("QT_QPA_PLATFORM", "offscreen");
  }
}

}  // namespace decotune::qt
