#include "svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "decotune/engine/number_format.hpp"

namespace decotune::cli {
namespace {

constexpr std::array<const char*, 6> kPalette{"#1f77b4", "#ff7f0e", "#2ca02c",
                                              "#d62728", "#9467bd", "#8c564b"};
constexpr int kTargetTicks = 6;
// Spans below these are widened (relative to the range's magnitude, and absolute).
constexpr double kMinRelativeSpan = 1e-12;
constexpr double kMinAbsoluteSpan = 1e-280;
constexpr double kMaxDouble = std::numeric_limits<double>::max();

// 10^n for n >= 0, exact up to n = 22.
double power_of_ten(int n) {
  if (n > 22) return std::pow(10.0, n);
  double p = 1.0;
  for (int i = 0; i < n; ++i) p *= 10.0;
  return p;
}

// k * m * 10^e, dividing by an exact power of ten for e < 0 so that 3 * 10^-1 is the double
// nearest 0.3 rather than 0.30000000000000004. Never -0.
double tick_value(double k, int m, int e) {
  const double v = e >= 0 ? k * m * power_of_ten(e) : k * m / power_of_ten(-e);
  return v == 0.0 ? 0.0 : v;
}

std::pair<double, double> pad_range(double lo, double hi) {
  const double magnitude = std::max(std::fabs(lo), std::fabs(hi));
  const double span = hi - lo;  // may overflow to +inf, which is wide enough
  if (span > kMinRelativeSpan * magnitude && span > kMinAbsoluteSpan) return {lo, hi};
  const double mid = lo * 0.5 + hi * 0.5;
  const double half = std::fabs(mid) > kMinAbsoluteSpan ? 0.1 * std::fabs(mid) : 1.0;
  return {std::max(mid - half, -kMaxDouble), std::min(mid + half, kMaxDouble)};
}

// One axis: [lo, hi] in axis units (log10 of the data for a log axis), tick positions in the
// same units and their labels.
struct Axis {
  double lo = 0.0, hi = 1.0;
  bool log = false;
  std::vector<double> ticks;
  std::vector<std::string> labels;

  // Position in [0, 1] along the axis; halves keep the differences finite for any doubles.
  [[nodiscard]] double fraction(double v) const {
    return (v * 0.5 - lo * 0.5) / (hi * 0.5 - lo * 0.5);
  }
};

std::string format_g(double v, int precision) {
  char buffer[40];
  const int n = decotune::c_snprintf(buffer, sizeof buffer, "%.*g", precision, v);
  return std::string(buffer, static_cast<std::size_t>(std::max(n, 0)));
}

Axis linear_axis(double lo, double hi) {
  Axis a;
  a.ticks = nice_ticks(lo, hi, kTargetTicks);
  a.lo = a.ticks.front();
  a.hi = a.ticks.back();
  // Enough significant digits that neighbouring labels differ (1000000 and 1000001), at least
  // %g's 6 and at most 15, beyond which doubles print noise.
  double magnitude = 0.0;
  for (double t : a.ticks) magnitude = std::max(magnitude, std::fabs(t));
  const double step = a.ticks.size() > 1 ? a.ticks[1] - a.ticks[0] : 0.0;
  int precision = 6;
  if (step > 0.0 && magnitude > 0.0) {
    const double digits = std::ceil(std::log10(magnitude / step)) + 1.0;
    precision = static_cast<int>(std::clamp(digits, 6.0, 15.0));
  }
  for (double t : a.ticks) a.labels.push_back(format_g(t, precision));
  return a;
}

// "0.001" .. "10000" in plain digits, "1e-5" and "1e6" beyond.
std::string power_of_ten_label(int e) {
  if (e >= -4 && e <= 4) return format_g(e >= 0 ? power_of_ten(e) : 1.0 / power_of_ten(-e), 6);
  return "1e" + std::to_string(e);
}

// lo, hi: the smallest and largest positive data values. The axis spans whole decades, with a
// tick every decade or every few decades (1, 2, 3, 4, 5, 10, ... of them), at most 9 ticks.
Axis log_axis(double lo, double hi) {
  Axis a;
  a.log = true;
  const double first = std::floor(std::log10(lo));
  double last = std::ceil(std::log10(hi));
  if (last <= first) last = first + 1.0;
  double step = 1.0, from = first, to = last;
  for (const double s : {1.0, 2.0, 3.0, 4.0, 5.0, 10.0, 20.0, 25.0, 50.0, 100.0, 200.0}) {
    step = s;
    from = std::floor(first / s) * s;
    to = std::ceil(last / s) * s;
    if ((to - from) / s + 1.0 <= 9.0) break;
  }
  std::vector<int> exponents;
  for (double e = from; e <= to + 0.5; e += step) exponents.push_back(static_cast<int>(e));
  for (int e : exponents) {
    a.ticks.push_back(e);
    a.labels.push_back(power_of_ten_label(e));
  }
  a.lo = a.ticks.front();
  a.hi = a.ticks.back();
  return a;
}

// Appends text with &, <, >, " escaped; control characters other than tab become spaces
// (XML 1.0 does not allow them).
void put_text(std::string& out, const std::string& text) {
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
}

// Appends a coordinate with at most 2 decimals and no trailing zeros ("12.5", "300", "0").
// Coordinates are within the document except by rounding; the clamp only bounds the text.
void put_num(std::string& out, double v) {
  v = std::clamp(v, -1e6, 1e6);
  char buffer[32];
  int n = decotune::c_snprintf(buffer, sizeof buffer, "%.2f", v);
  while (n > 0 && buffer[n - 1] == '0') --n;
  if (n > 0 && buffer[n - 1] == '.') --n;
  std::string s(buffer, static_cast<std::size_t>(std::max(n, 0)));
  if (s == "-0") s = "0";
  out += s;
}

// Appends ` name="value"` with a numeric value.
void put_attr(std::string& out, const char* name, double v) {
  out += ' ';
  out += name;
  out += "=\"";
  put_num(out, v);
  out += '"';
}

struct Point {
  double x, y;
};

bool finite_point(double x, double y) { return std::isfinite(x) && std::isfinite(y); }

// The curve in pixels, one vector per run of finite points.
std::vector<std::vector<Point>> segments(const PlotSeries& s, const Axis& xa, const Axis& ya) {
  std::vector<std::vector<Point>> out(1);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (!finite_point(s.x[i], s.y[i])) {
      if (!out.back().empty()) out.emplace_back();
      continue;
    }
    if (ya.log && s.y[i] <= 0.0) continue;
    const double yv = ya.log ? std::log10(s.y[i]) : s.y[i];
    out.back().push_back({kPlotLeft + xa.fraction(s.x[i]) * kPlotWidth,
                          kPlotTop + (1.0 - ya.fraction(yv)) * kPlotHeight});
  }
  if (out.back().empty()) out.pop_back();
  return out;
}

// Keeps, of each run of consecutive points in one pixel column, the lowest and the highest, in
// their original order.
std::vector<Point> thin(const std::vector<Point>& points) {
  const auto column = [](double px) {
    return static_cast<long>(std::clamp(std::floor(px - kPlotLeft), 0.0, kPlotWidth - 1.0));
  };
  std::vector<Point> out;
  std::size_t i = 0;
  while (i < points.size()) {
    const long col = column(points[i].x);
    std::size_t low = i, high = i, j = i;
    for (; j < points.size() && column(points[j].x) == col; ++j) {
      if (points[j].y < points[low].y) low = j;
      if (points[j].y > points[high].y) high = j;
    }
    out.push_back(points[std::min(low, high)]);
    if (low != high) out.push_back(points[std::max(low, high)]);
    i = j;
  }
  return out;
}

void put_axes(std::string& out, const Axis& xa, const Axis& ya) {
  const double bottom = kPlotTop + kPlotHeight;
  const double right = kPlotLeft + kPlotWidth;
  out += "<g class=\"grid\" stroke=\"#e6e6e6\">\n";
  for (double t : xa.ticks) {
    const double px = kPlotLeft + xa.fraction(t) * kPlotWidth;
    out += "<line";
    put_attr(out, "x1", px);
    put_attr(out, "y1", kPlotTop);
    put_attr(out, "x2", px);
    put_attr(out, "y2", bottom);
    out += "/>\n";
  }
  for (double t : ya.ticks) {
    const double py = kPlotTop + (1.0 - ya.fraction(t)) * kPlotHeight;
    out += "<line";
    put_attr(out, "x1", kPlotLeft);
    put_attr(out, "y1", py);
    put_attr(out, "x2", right);
    put_attr(out, "y2", py);
    out += "/>\n";
  }
  out += "</g>\n<rect class=\"frame\"";
  put_attr(out, "x", kPlotLeft);
  put_attr(out, "y", kPlotTop);
  put_attr(out, "width", kPlotWidth);
  put_attr(out, "height", kPlotHeight);
  out += " fill=\"none\" stroke=\"#333\"/>\n";

  out += "<g class=\"x-axis\" stroke=\"#333\" text-anchor=\"middle\">\n";
  for (std::size_t i = 0; i < xa.ticks.size(); ++i) {
    const double px = kPlotLeft + xa.fraction(xa.ticks[i]) * kPlotWidth;
    out += "<line";
    put_attr(out, "x1", px);
    put_attr(out, "y1", bottom);
    put_attr(out, "x2", px);
    put_attr(out, "y2", bottom + 5);
    out += "/><text";
    put_attr(out, "x", px);
    put_attr(out, "y", bottom + 19);
    out += " stroke=\"none\">";
    put_text(out, xa.labels[i]);
    out += "</text>\n";
  }
  out += "</g>\n<g class=\"y-axis\" stroke=\"#333\" text-anchor=\"end\">\n";
  for (std::size_t i = 0; i < ya.ticks.size(); ++i) {
    const double py = kPlotTop + (1.0 - ya.fraction(ya.ticks[i])) * kPlotHeight;
    out += "<line";
    put_attr(out, "x1", kPlotLeft - 5);
    put_attr(out, "y1", py);
    put_attr(out, "x2", kPlotLeft);
    put_attr(out, "y2", py);
    out += "/><text";
    put_attr(out, "x", kPlotLeft - 8);
    put_attr(out, "y", py);
    out += " dy=\"0.35em\" stroke=\"none\">";
    put_text(out, ya.labels[i]);
    out += "</text>\n";
  }
  out += "</g>\n";
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (hi < lo) std::swap(lo, hi);
  std::tie(lo, hi) = pad_range(lo, hi);
  target = std::max(target, 2);

  const double raw = (hi * 0.5 - lo * 0.5) / target * 2.0;  // the span per tick, no overflow
  const int e0 = static_cast<int>(std::floor(std::log10(raw)));
  bool found = false;
  double best_miss = 0.0, best_span = 0.0, best_kmin = 0.0, best_count = 0.0;
  int best_m = 1, best_e = 0;
  for (int e = e0 - 1; e <= e0 + 1; ++e) {
    for (const int m : {1, 2, 5}) {
      const double step = tick_value(1.0, m, e);
      if (!(step > 0.0) || !std::isfinite(step)) continue;
      // The tolerance keeps 0.3 / 0.1 = 2.9999999999999996 from adding a tick below 0.3.
      const double kmin = std::floor(lo / step + 1e-9);
      const double kmax = std::ceil(hi / step - 1e-9);
      const double count = kmax - kmin + 1.0;
      // Near DBL_MAX the fitting steps may overflow; then fall back rather than crowd the axis.
      if (!(count >= 2.0 && count <= 3.0 * target + 2.0)) continue;
      if (!std::isfinite(tick_value(kmin, m, e)) || !std::isfinite(tick_value(kmax, m, e))) {
        continue;
      }
      // Closest count first, then the tighter axis, then (steps ascend) the larger step.
      const double miss = std::fabs(count - target);
      const double axis_span = (count - 1.0) * step;
      if (!found || miss < best_miss || (miss == best_miss && axis_span <= best_span)) {
        found = true;
        best_miss = miss;
        best_span = axis_span;
        best_kmin = kmin;
        best_count = count;
        best_m = m;
        best_e = e;
      }
    }
  }
  if (!found) return {lo, hi};
  std::vector<double> ticks;
  for (double i = 0.0; i < best_count; i += 1.0) {
    ticks.push_back(tick_value(best_kmin + i, best_m, best_e));
  }
  return ticks;
}

std::string render_svg(const PlotSpec& spec) {
  for (const PlotSeries& s : spec.series) {
    if (s.x.size() != s.y.size()) {
      throw std::invalid_argument("svg plot: series \"" + s.label + "\" has " +
                                  std::to_string(s.x.size()) + " x values but " +
                                  std::to_string(s.y.size()) + " y values");
    }
  }

  // The ranges of the drawable points: finite, and positive y on a log axis.
  double x_lo = kMaxDouble, x_hi = -kMaxDouble, y_lo = kMaxDouble, y_hi = -kMaxDouble;
  bool any = false;
  for (const PlotSeries& s : spec.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!finite_point(s.x[i], s.y[i]) || (spec.log_y && s.y[i] <= 0.0)) continue;
      any = true;
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i]);
      y_hi = std::max(y_hi, s.y[i]);
    }
  }
  if (!any) {
    x_lo = 0.0;
    x_hi = 1.0;
    y_lo = spec.log_y ? 1.0 : 0.0;
    y_hi = spec.log_y ? 10.0 : 1.0;
  }
  const Axis xa = linear_axis(x_lo, x_hi);
  const Axis ya = spec.log_y ? log_axis(y_lo, y_hi) : linear_axis(y_lo, y_hi);

  std::string out;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\"";
  put_attr(out, "width", kSvgWidth);
  put_attr(out, "height", kSvgHeight);
  out += " viewBox=\"0 0 ";
  put_num(out, kSvgWidth);
  out += ' ';
  put_num(out, kSvgHeight);
  out += "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out += "<defs><clipPath id=\"plot-area\"><rect";
  put_attr(out, "x", kPlotLeft);
  put_attr(out, "y", kPlotTop);
  put_attr(out, "width", kPlotWidth);
  put_attr(out, "height", kPlotHeight);
  out += "/></clipPath></defs>\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";

  if (!spec.title.empty()) {
    out += "<text class=\"title\"";
    put_attr(out, "x", kPlotLeft + kPlotWidth / 2);
    put_attr(out, "y", 24);
    out += " text-anchor=\"middle\" font-size=\"16\">";
    put_text(out, spec.title);
    out += "</text>\n";
  }
  put_axes(out, xa, ya);
  if (!spec.x_label.empty()) {
    out += "<text class=\"x-label\"";
    put_attr(out, "x", kPlotLeft + kPlotWidth / 2);
    put_attr(out, "y", kPlotTop + kPlotHeight + 40);
    out += " text-anchor=\"middle\">";
    put_text(out, spec.x_label);
    out += "</text>\n";
  }
  if (!spec.y_label.empty()) {
    out += "<text class=\"y-label\" transform=\"rotate(-90)\"";
    put_attr(out, "x", -(kPlotTop + kPlotHeight / 2));
    put_attr(out, "y", 16);
    out += " text-anchor=\"middle\">";
    put_text(out, spec.y_label);
    out += "</text>\n";
  }

  if (!spec.series.empty()) {
    out +=
        "<g class=\"series\" clip-path=\"url(#plot-area)\" fill=\"none\" stroke-width=\"1.5\" "
        "stroke-linejoin=\"round\">\n";
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const PlotSeries& s = spec.series[k];
      const char* colour = kPalette[k % kPalette.size()];
      const bool thinned = static_cast<double>(s.x.size()) > 2.0 * kPlotWidth;
      for (std::vector<Point> seg : segments(s, xa, ya)) {
        if (thinned) seg = thin(seg);
        if (seg.size() == 1) {
          out += "<circle";
          put_attr(out, "cx", seg[0].x);
          put_attr(out, "cy", seg[0].y);
          out += " r=\"2\" stroke=\"none\" fill=\"";
          out += colour;
          out += "\"/>\n";
          continue;
        }
        out += "<polyline stroke=\"";
        out += colour;
        out += "\" points=\"";
        for (std::size_t i = 0; i < seg.size(); ++i) {
          if (i) out += ' ';
          put_num(out, seg[i].x);
          out += ',';
          put_num(out, seg[i].y);
        }
        out += "\"/>\n";
      }
    }
    out += "</g>\n<g class=\"legend\">\n";
    const double left = kPlotLeft + kPlotWidth + 15;
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      const double y = kPlotTop + 10 + 20 * static_cast<double>(k);
      const char* colour = kPalette[k % kPalette.size()];
      out += "<line";
      put_attr(out, "x1", left);
      put_attr(out, "y1", y);
      put_attr(out, "x2", left + 20);
      put_attr(out, "y2", y);
      out += " stroke=\"";
      out += colour;
      out += "\" stroke-width=\"2\"/><text";
      put_attr(out, "x", left + 26);
      put_attr(out, "y", y);
      out += " dy=\"0.35em\">";
      put_text(out, spec.series[k].label);
      out += "</text>\n";
    }
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

std::string render_tornado_svg(const TornadoSpec& spec) {
  constexpr double left = 110, width = 520, top = 50, row = 30;
  const double rows = static_cast<double>(std::max<std::size_t>(spec.bars.size(), 1));
  const double height = rows * row;
  const double doc_height = top + height + 60;

  // The range of every finite value, the centre included.
  double lo = kMaxDouble, hi = -kMaxDouble;
  auto extend = [&](double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  extend(spec.centre);
  for (const TornadoBar& b : spec.bars) {
    for (double v : {b.inner_low, b.inner_high, b.outer_low, b.outer_high}) extend(v);
  }
  if (lo > hi) {
    lo = 0.0;
    hi = 1.0;
  }
  const bool log = lo > 0.0 && hi / lo > 100.0;
  const Axis xa = log ? log_axis(lo, hi) : linear_axis(lo, hi);
  const auto px = [&](double v) {
    const double a = log ? std::log10(v) : v;
    return left + std::clamp(xa.fraction(a), 0.0, 1.0) * width;
  };

  std::string out;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\"";
  put_attr(out, "width", kSvgWidth);
  put_attr(out, "height", doc_height);
  out += " viewBox=\"0 0 ";
  put_num(out, kSvgWidth);
  out += ' ';
  put_num(out, doc_height);
  out += "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!spec.title.empty()) {
    out += "<text class=\"title\"";
    put_attr(out, "x", left + width / 2);
    put_attr(out, "y", 24);
    out += " text-anchor=\"middle\" font-size=\"16\">";
    put_text(out, spec.title);
    out += "</text>\n";
  }

  const double bottom = top + height;
  out += "<g class=\"grid\" stroke=\"#e6e6e6\">\n";
  for (double t : xa.ticks) {
    const double x = left + xa.fraction(t) * width;
    out += "<line";
    put_attr(out, "x1", x);
    put_attr(out, "y1", top);
    put_attr(out, "x2", x);
    put_attr(out, "y2", bottom);
    out += "/>\n";
  }
  out += "</g>\n<g class=\"x-axis\" stroke=\"#333\" text-anchor=\"middle\">\n";
  out += "<line";
  put_attr(out, "x1", left);
  put_attr(out, "y1", bottom);
  put_attr(out, "x2", left + width);
  put_attr(out, "y2", bottom);
  out += "/>\n";
  for (std::size_t i = 0; i < xa.ticks.size(); ++i) {
    const double x = left + xa.fraction(xa.ticks[i]) * width;
    out += "<line";
    put_attr(out, "x1", x);
    put_attr(out, "y1", bottom);
    put_attr(out, "x2", x);
    put_attr(out, "y2", bottom + 5);
    out += "/><text";
    put_attr(out, "x", x);
    put_attr(out, "y", bottom + 19);
    out += " stroke=\"none\">";
    put_text(out, xa.labels[i]);
    out += "</text>\n";
  }
  out += "</g>\n";
  if (!spec.x_label.empty()) {
    out += "<text class=\"x-label\"";
    put_attr(out, "x", left + width / 2);
    put_attr(out, "y", bottom + 40);
    out += " text-anchor=\"middle\">";
    put_text(out, spec.x_label);
    out += "</text>\n";
  }

  // A bar spanning the centre and the finite values of one change.
  auto bar = [&](const char* cls, double y, double h, double a, double b, const char* fill) {
    double from = spec.centre, to = spec.centre;
    for (double v : {a, b}) {
      if (!std::isfinite(v)) continue;
      from = std::min(from, v);
      to = std::max(to, v);
    }
    out += "<rect class=\"";
    out += cls;
    out += "\"";
    put_attr(out, "x", px(from));
    put_attr(out, "y", y - h / 2);
    put_attr(out, "width", std::max(px(to) - px(from), 1.0));
    put_attr(out, "height", h);
    out += " fill=\"";
    out += fill;
    out += "\"/>\n";
  };
  out += "<g class=\"bars\">\n";
  for (std::size_t k = 0; k < spec.bars.size(); ++k) {
    const TornadoBar& b = spec.bars[k];
    const double y = top + row * (static_cast<double>(k) + 0.5);
    out += "<text class=\"bar-label\"";
    put_attr(out, "x", left - 8);
    put_attr(out, "y", y);
    out += " dy=\"0.35em\" text-anchor=\"end\">";
    put_text(out, b.label);
    out += "</text>\n";
    bar("bar-outer", y, 6, b.outer_low, b.outer_high, "#9ecae1");
    bar("bar-inner", y, 16, b.inner_low, b.inner_high, kPalette[0]);
    for (int side = 0; side < 2; ++side) {
      const double v = side == 0 ? b.inner_low : b.inner_high;
      if (!std::isfinite(v)) continue;
      out += "<circle class=\"";
      out += side == 0 ? "marker-low" : "marker-high";
      out += "\"";
      put_attr(out, "cx", px(v));
      put_attr(out, "cy", y);
      out += " r=\"3.5\" stroke=\"#333\" fill=\"";
      out += side == 0 ? "#333" : "white";
      out += "\"/>\n";
    }
  }
  out += "</g>\n";
  if (std::isfinite(spec.centre)) {
    out += "<line class=\"centre\"";
    put_attr(out, "x1", px(spec.centre));
    put_attr(out, "y1", top - 5);
    put_attr(out, "x2", px(spec.centre));
    put_attr(out, "y2", bottom);
    out += " stroke=\"#d62728\" stroke-width=\"1.5\"/>\n";
  }

  // The legend, right of the plot.
  const double lx = left + width + 15;
  out += "<g class=\"legend\">\n";
  const std::array<std::pair<std::string, std::string>, 5> entries{{
      {"rect-inner", spec.inner_label},
      {"rect-outer", spec.outer_label},
      {"low", "- side"},
      {"high", "+ side"},
      {"centre", "tuned"},
  }};
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const double y = top + 10 + 20 * static_cast<double>(k);
    const std::string& kind = entries[k].first;
    if (kind == "rect-inner" || kind == "rect-outer") {
      const double h = kind == "rect-inner" ? 12 : 5;
      out += "<rect";
      put_attr(out, "x", lx);
      put_attr(out, "y", y - h / 2);
      put_attr(out, "width", 20);
      put_attr(out, "height", h);
      out += kind == "rect-inner" ? " fill=\"#1f77b4\"/>" : " fill=\"#9ecae1\"/>";
    } else if (kind == "centre") {
      out += "<line";
      put_attr(out, "x1", lx);
      put_attr(out, "y1", y);
      put_attr(out, "x2", lx + 20);
      put_attr(out, "y2", y);
      out += " stroke=\"#d62728\" stroke-width=\"1.5\"/>";
    } else {
      out += "<circle";
      put_attr(out, "cx", lx + 10);
      put_attr(out, "cy", y);
      out += kind == "low" ? " r=\"3.5\" stroke=\"#333\" fill=\"#333\"/>"
                           : " r=\"3.5\" stroke=\"#333\" fill=\"white\"/>";
    }
    out += "<text";
    put_attr(out, "x", lx + 26);
    put_attr(out, "y", y);
    out += " dy=\"0.35em\">";
    put_text(out, entries[k].second);
    out += "</text>\n";
  }
  out += "</g>\n</svg>\n";
  return out;
}

}  // namespace decotune::cli
