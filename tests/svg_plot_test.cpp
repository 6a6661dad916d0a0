// The SVG line-plot writer: documents whose tags balance, escaped text, nice tick values, NaN
// breaks, thinning of long series with spikes kept, log axes at powers of ten, and no NaN or
// infinity in the text for degenerate input.
#include "svg_plot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace decotune::cli {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

// Checks the subset of XML the writer emits: every tag closed or self-closing and properly
// nested, one <svg> root, attribute values quoted, entities only &amp; &lt; &gt; &quot;.
// Returns an empty string or what is wrong.
std::string xml_problem(const std::string& svg) {
  std::vector<std::string> open;
  std::size_t roots = 0;
  std::size_t i = 0;
  while (i < svg.size()) {
    if (svg[i] == '&') {
      bool known = false;
      for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;"}) {
        known = known || svg.compare(i, std::string(e).size(), e) == 0;
      }
      if (!known) return "bare & at " + std::to_string(i);
      ++i;
      continue;
    }
    if (svg[i] == '>') return "bare > at " + std::to_string(i);
    if (svg[i] != '<') {
      ++i;
      continue;
    }
    // The end of the tag, skipping quoted attribute values.
    std::size_t end = i + 1;
    bool quoted = false;
    for (; end < svg.size() && (quoted || svg[end] != '>'); ++end) {
      if (svg[end] == '"') quoted = !quoted;
      if (svg[end] == '<') return "< inside a tag at " + std::to_string(end);
    }
    if (end == svg.size()) return "unterminated tag at " + std::to_string(i);
    const bool closing = svg[i + 1] == '/';
    const bool self_closing = svg[end - 1] == '/';
    const std::size_t name_start = i + (closing ? 2 : 1);
    std::size_t name_end = name_start;
    while (name_end < end &&
           (std::isalnum(static_cast<unsigned char>(svg[name_end])) || svg[name_end] == '-')) {
      ++name_end;
    }
    const std::string name = svg.substr(name_start, name_end - name_start);
    if (name.empty()) return "tag without a name at " + std::to_string(i);
    if (closing) {
      if (open.empty() || open.back() != name) return "unbalanced </" + name + ">";
      open.pop_back();
    } else {
      if (open.empty()) ++roots;
      if (open.empty() && name != "svg") return "root is <" + name + ">";
      if (!self_closing) open.push_back(name);
    }
    i = end + 1;
  }
  if (!open.empty()) return "<" + open.back() + "> not closed";
  if (roots != 1) return std::to_string(roots) + " root elements";
  return "";
}

struct Pt {
  double x, y;
};

// The points of every polyline, in document order.
std::vector<std::vector<Pt>> polylines(const std::string& svg) {
  std::vector<std::vector<Pt>> out;
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1)) {
    const std::size_t start = svg.find("points=\"", at) + 8;
    const std::size_t end = svg.find('"', start);
    std::vector<Pt> points;
    std::size_t pos = start;
    while (pos < end) {
      char* next = nullptr;
      const double x = std::strtod(svg.c_str() + pos, &next);
      pos = static_cast<std::size_t>(next - svg.c_str()) + 1;  // past the comma
      const double y = std::strtod(svg.c_str() + pos, &next);
      pos = static_cast<std::size_t>(next - svg.c_str()) + 1;  // past the space, or the end
      points.push_back({x, y});
    }
    out.push_back(points);
  }
  return out;
}

// The contents of the <text> elements in <g class="name">.
std::vector<std::string> group_texts(const std::string& svg, const std::string& name) {
  const std::size_t start = svg.find("<g class=\"" + name + "\"");
  if (start == std::string::npos) return {};
  const std::size_t end = svg.find("</g>", start);
  std::vector<std::string> out;
  for (std::size_t at = svg.find("<text", start); at < end; at = svg.find("<text", at + 1)) {
    const std::size_t open_end = svg.find('>', at) + 1;
    out.push_back(svg.substr(open_end, svg.find("</text>", open_end) - open_end));
  }
  return out;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

PlotSeries line(const std::string& label, std::size_t n, double slope) {
  PlotSeries s{label, {}, {}};
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(0.1 * static_cast<double>(i));
    s.y.push_back(slope * static_cast<double>(i));
  }
  return s;
}

void expect_in_plot_area(const std::vector<std::vector<Pt>>& lines) {
  for (const auto& points : lines) {
    for (const Pt& p : points) {
      EXPECT_GE(p.x, kPlotLeft - 0.01);
      EXPECT_LE(p.x, kPlotLeft + kPlotWidth + 0.01);
      EXPECT_GE(p.y, kPlotTop - 0.01);
      EXPECT_LE(p.y, kPlotTop + kPlotHeight + 0.01);
    }
  }
}

TEST(SvgPlotTicks, KnownRanges) {
  EXPECT_EQ(nice_ticks(0, 10, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(10, 0, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(0, 1, 6), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1}));
  EXPECT_EQ(nice_ticks(-1, 1, 6), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  // 7 ticks of 0.1 and 5 of 0.2 miss the target by one each; 0.1 spans the data tighter.
  EXPECT_EQ(nice_ticks(0.3, 0.9, 6), (std::vector<double>{0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9}));
  // Loose: the ticks enclose the data.
  EXPECT_EQ(nice_ticks(0.13, 9.7, 6), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(nice_ticks(-37, 112, 6), (std::vector<double>{-50, 0, 50, 100, 150}));
}

TEST(SvgPlotTicks, StepsAreOneTwoOrFiveTimesAPowerOfTenAndCountsNearTheTarget) {
  for (double lo : {-1234.5, -3.0, 0.0, 0.001, 7.0, 1e4}) {
    for (double span : {1e-6, 0.37, 1.0, 9.9, 12.0, 250.0, 3.3e5}) {
      const std::vector<double> t = nice_ticks(lo, lo + span, 6);
      ASSERT_GE(t.size(), 4u) << lo << " " << span;
      EXPECT_LE(t.size(), 9u) << lo << " " << span;
      const double step = t[1] - t[0];
      EXPECT_LE(t.front(), lo + 1e-9 * step);
      EXPECT_GE(t.back(), lo + span - 1e-9 * step);
      const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
      EXPECT_TRUE(std::fabs(mantissa - 1) < 1e-3 || std::fabs(mantissa - 2) < 1e-3 ||
                  std::fabs(mantissa - 5) < 1e-3)
          << lo << " " << span << " step " << step;
    }
  }
}

TEST(SvgPlotTicks, DegenerateRanges) {
  EXPECT_EQ(nice_ticks(5, 5, 6).front(), 4.4);
  EXPECT_EQ(nice_ticks(5, 5, 6).back(), 5.6);
  EXPECT_EQ(nice_ticks(0, 0, 6), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
  EXPECT_TRUE(nice_ticks(kNaN, 1, 6).empty());
  EXPECT_TRUE(nice_ticks(0, kInf, 6).empty());
  const std::vector<double> huge = nice_ticks(-1.7e308, 1.7e308, 6);
  ASSERT_GE(huge.size(), 2u);
  for (double t : huge) EXPECT_TRUE(std::isfinite(t));
  EXPECT_EQ(nice_ticks(0, 10, 0).size(), 2u);  // target below 2 counts as 2: 0 and 10
}

TEST(SvgPlotDocument, WellFormedWithTitleLabelsAndLegend) {
  PlotSpec spec{"Position error", "t [s]", "e [m]", {}, false};
  for (int k = 0; k < 8; ++k) {
    std::string label = "s";  // appended, not "s" + ...: GCC 12 warns falsely on that
    label += std::to_string(k);
    spec.series.push_back(line(label, 50, k + 1.0));
  }
  const std::string svg = render_svg(spec);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  ASSERT_GE(svg.size(), 7u);
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("width=\"800\" height=\"450\""), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 8u);
  for (std::size_t at = svg.find("<polyline"); at != std::string::npos;
       at = svg.find("<polyline", at + 1)) {
    EXPECT_EQ(svg.compare(svg.find('>', at) - 1, 2, "/>"), 0);
  }
  EXPECT_NE(svg.find(">Position error</text>"), std::string::npos);
  EXPECT_NE(svg.find(">t [s]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">e [m]</text>"), std::string::npos);
  EXPECT_EQ(group_texts(svg, "legend"),
            (std::vector<std::string>{"s0", "s1", "s2", "s3", "s4", "s5", "s6", "s7"}));
  // Six colours, then the palette cycles: series 6 has series 0's colour.
  EXPECT_EQ(count(svg, "stroke=\"#1f77b4\""), 4u);  // 2 polylines, 2 legend lines
  EXPECT_EQ(count(svg, "stroke=\"#ff7f0e\""), 4u);
  EXPECT_EQ(count(svg, "stroke=\"#8c564b\""), 2u);
  expect_in_plot_area(polylines(svg));
  EXPECT_NE(svg.find("clip-path=\"url(#plot-area)\""), std::string::npos);
}

TEST(SvgPlotDocument, TextIsEscaped) {
  PlotSpec spec{"a < b & \"c\" > d", "x<", "y&", {line("<tag attr=\"v\">&", 3, 1.0)}, false};
  const std::string svg = render_svg(spec);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find(">a &lt; b &amp; &quot;c&quot; &gt; d</text>"), std::string::npos);
  EXPECT_NE(svg.find(">x&lt;</text>"), std::string::npos);
  EXPECT_NE(svg.find(">y&amp;</text>"), std::string::npos);
  EXPECT_NE(svg.find(">&lt;tag attr=&quot;v&quot;&gt;&amp;</text>"), std::string::npos);
  EXPECT_EQ(svg.find("<tag"), std::string::npos);
}

TEST(SvgPlotDocument, AxisTickLabelsForAKnownRange) {
  PlotSeries s{"s", {0, 5, 10}, {0, 0.5, 1}};
  const std::string svg = render_svg({"", "", "", {s}, false});
  EXPECT_EQ(group_texts(svg, "x-axis"), (std::vector<std::string>{"0", "2", "4", "6", "8", "10"}));
  EXPECT_EQ(group_texts(svg, "y-axis"),
            (std::vector<std::string>{"0", "0.2", "0.4", "0.6", "0.8", "1"}));
  // The data's corners are the plot area's corners.
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 3u);
  EXPECT_DOUBLE_EQ(lines[0][0].x, kPlotLeft);
  EXPECT_DOUBLE_EQ(lines[0][0].y, kPlotTop + kPlotHeight);
  EXPECT_DOUBLE_EQ(lines[0][2].x, kPlotLeft + kPlotWidth);
  EXPECT_DOUBLE_EQ(lines[0][2].y, kPlotTop);
}

TEST(SvgPlotDocument, NeighbouringLabelsDifferOnANarrowRange) {
  PlotSeries s{"s", {0, 1}, {1e6, 1e6 + 1}};
  const std::vector<std::string> labels =
      group_texts(render_svg({"", "", "", {s}, false}), "y-axis");
  ASSERT_GE(labels.size(), 2u);
  for (std::size_t i = 1; i < labels.size(); ++i) EXPECT_NE(labels[i], labels[i - 1]);
}

TEST(SvgPlotSeries, NonFinitePointsSplitTheCurve) {
  PlotSeries s = line("s", 10, 1.0);
  s.y[5] = kNaN;
  std::string svg = render_svg({"", "", "", {s}, false});
  EXPECT_EQ(xml_problem(svg), "");
  auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 5u);
  EXPECT_EQ(lines[1].size(), 4u);

  // Infinite x, and runs of several non-finite points, break the same way; a lone point between
  // two breaks is a dot.
  s.x[2] = kInf;
  s.y[6] = -kInf;
  s.y[8] = kNaN;
  svg = render_svg({"", "", "", {s}, false});
  EXPECT_EQ(xml_problem(svg), "");
  lines = polylines(svg);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), 2u);        // 0, 1
  EXPECT_EQ(lines[1].size(), 2u);        // 3, 4
  EXPECT_EQ(count(svg, "<circle"), 2u);  // 7 and 9
  EXPECT_EQ(lower(svg).find("nan"), std::string::npos);
  EXPECT_EQ(lower(svg).find("inf"), std::string::npos);
}

TEST(SvgPlotSeries, LongSeriesAreThinnedAndKeepTheirSpikes) {
  PlotSeries s{"long", {}, {}};
  const std::size_t n = 100000;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = 1e-4 * static_cast<double>(i);
    s.x.push_back(t);
    s.y.push_back(std::sin(t));
  }
  s.y[54321] = 100.0;  // one sample, far narrower than a pixel
  s.y[76543] = -20.0;
  const std::string svg = render_svg({"", "", "", {s}, false});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_LT(svg.size(), 40000u);
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_LE(lines[0].size(), static_cast<std::size_t>(2 * kPlotWidth));
  EXPECT_GE(lines[0].size(), static_cast<std::size_t>(kPlotWidth));
  double top = kPlotTop + kPlotHeight, bottom = kPlotTop;
  for (const Pt& p : lines[0]) {
    top = std::min(top, p.y);
    bottom = std::max(bottom, p.y);
  }
  // The y ticks are -20 .. 100, so the spikes touch the top and the bottom of the plot area.
  EXPECT_EQ(group_texts(svg, "y-axis").front(), "-20");
  EXPECT_EQ(group_texts(svg, "y-axis").back(), "100");
  EXPECT_DOUBLE_EQ(top, kPlotTop);
  EXPECT_DOUBLE_EQ(bottom, kPlotTop + kPlotHeight);
  // The order along x is kept.
  for (std::size_t i = 1; i < lines[0].size(); ++i) EXPECT_GE(lines[0][i].x, lines[0][i - 1].x);
}

TEST(SvgPlotSeries, ShortSeriesAreNotThinned) {
  const std::string svg = render_svg({"", "", "", {line("s", 1000, 1.0)}, false});
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].size(), 1000u);
}

TEST(SvgPlotSeries, MismatchedLengthsThrowNamingTheSeries) {
  PlotSeries bad{"velocity error", {0, 1, 2}, {0, 1}};
  try {
    render_svg({"", "", "", {line("fine", 3, 1.0), bad}, false});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("velocity error"), std::string::npos) << e.what();
  }
}

TEST(SvgPlotLogAxis, TicksAtPowersOfTenAndNonPositivePointsSkipped) {
  PlotSeries s{"err", {0, 1, 2, 3, 4, 5}, {0.02, 0.5, 0.0, -3.0, 7.0, 60.0}};
  const std::string svg = render_svg({"", "", "", {s}, true});
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(group_texts(svg, "y-axis"),
            (std::vector<std::string>{"0.01", "0.1", "1", "10", "100"}));
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);  // skipped, not broken
  ASSERT_EQ(lines[0].size(), 4u);
  // 10 is three decades of four above 0.01.
  PlotSeries ten{"ten", {0, 1}, {10, 10}};
  const auto ten_lines = polylines(render_svg({"", "", "", {s, ten}, true}));
  ASSERT_EQ(ten_lines.size(), 2u);
  EXPECT_NEAR(ten_lines[1][0].y, kPlotTop + kPlotHeight / 4, 0.01);
}

TEST(SvgPlotLogAxis, ManyDecadesUseAWiderIntegerStep) {
  PlotSeries s{"wide", {0, 1}, {1e-12, 1e12}};
  const std::vector<std::string> labels =
      group_texts(render_svg({"", "", "", {s}, true}), "y-axis");
  ASSERT_GE(labels.size(), 4u);
  EXPECT_LE(labels.size(), 9u);
  EXPECT_EQ(labels.front(), "1e-12");
  EXPECT_EQ(labels.back(), "1e12");
  for (const std::string& l : labels) {
    EXPECT_TRUE(l == "1" || l.rfind("1e", 0) == 0 || l.rfind("0.", 0) == 0 ||
                l.find_first_not_of("10") == std::string::npos)
        << l;
  }
}

TEST(SvgPlotDegenerate, NoNanOrInfinityInTheText) {
  const PlotSeries all_equal{"flat", {0, 1, 2, 3}, {2.5, 2.5, 2.5, 2.5}};
  const PlotSeries one_point{"one", {3}, {4}};
  const PlotSeries empty{"empty", {}, {}};
  const PlotSeries all_nan{"nothing", {kNaN, 1, 2}, {0, kNaN, kInf}};
  const PlotSeries zero{"zero", {0, 0}, {0, 0}};
  const PlotSeries huge{"huge", {-1.7e308, 1.7e308}, {-1.7e308, 1.7e308}};
  const PlotSeries tiny{"tiny", {0, 1e-310}, {4.9e-324, 1e-320}};
  const PlotSeries negative{"negative", {0, 1}, {-1, -2}};
  const std::vector<PlotSpec> specs = {
      {},
      {"t", "x", "y", {}, true},
      {"", "", "", {empty}, false},
      {"", "", "", {one_point}, false},
      {"", "", "", {one_point}, true},
      {"", "", "", {all_equal}, false},
      {"", "", "", {all_equal}, true},
      {"", "", "", {all_nan}, false},
      {"", "", "", {zero}, false},
      {"", "", "", {zero}, true},
      {"", "", "", {huge}, false},
      {"", "", "", {huge}, true},
      {"", "", "", {tiny}, false},
      {"", "", "", {tiny}, true},
      {"", "", "", {negative}, true},
      {"", "", "", {empty, one_point, all_equal, all_nan, zero}, false},
  };
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const std::string svg = render_svg(specs[i]);
    EXPECT_EQ(xml_problem(svg), "") << "spec " << i;
    EXPECT_EQ(lower(svg).find("nan"), std::string::npos) << "spec " << i;
    EXPECT_EQ(lower(svg).find("inf"), std::string::npos) << "spec " << i;
    EXPECT_GE(group_texts(svg, "x-axis").size(), 2u) << "spec " << i;
    EXPECT_GE(group_texts(svg, "y-axis").size(), 2u) << "spec " << i;
    expect_in_plot_area(polylines(svg));
  }
}

TEST(SvgPlotDegenerate, OnePointIsADotAndAFlatLineSitsInsideAPaddedRange) {
  const PlotSeries one_point{"one", {3}, {4}};
  std::string svg = render_svg({"", "", "", {one_point}, false});
  EXPECT_EQ(count(svg, "<polyline"), 0u);
  EXPECT_EQ(count(svg, "<circle"), 1u);

  const PlotSeries flat{"flat", {0, 1, 2, 3}, {2.5, 2.5, 2.5, 2.5}};
  svg = render_svg({"", "", "", {flat}, false});
  const auto lines = polylines(svg);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_GT(lines[0][0].y, kPlotTop);
  EXPECT_LT(lines[0][0].y, kPlotTop + kPlotHeight);
}

TEST(SvgTornado, WellFormedWithOneBarOfEachKindPerRowInOrder) {
  TornadoSpec spec{"Cost <sensitivity>", "cost", "-10 % .. +10 %", "-50 % .. +50 %", 1.0, {}};
  spec.bars = {{"k1", 1.5, 1.2, 3.0, 2.0}, {"alpha_c", 0.9, 1.1, 0.8, kNaN}, {"eps_o", 1, 1, 1, 1}};
  const std::string svg = render_tornado_svg(spec);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_EQ(count(svg, "class=\"bar-inner\""), 3u);
  EXPECT_EQ(count(svg, "class=\"bar-outer\""), 3u);
  EXPECT_EQ(count(svg, "class=\"centre\""), 1u);
  EXPECT_NE(svg.find("Cost &lt;sensitivity&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  // The labels in the spec's order, top to bottom.
  const std::size_t k1 = svg.find(">k1<"), alpha = svg.find(">alpha_c<"), eps = svg.find(">eps_o<");
  ASSERT_NE(k1, std::string::npos);
  EXPECT_LT(k1, alpha);
  EXPECT_LT(alpha, eps);
  // Two markers per bar with finite inner values.
  EXPECT_EQ(count(svg, "class=\"marker-low\""), 3u);
  EXPECT_EQ(count(svg, "class=\"marker-high\""), 3u);
}

TEST(SvgTornado, WideRangesUseALogAxisAndEmptySpecsStillRender) {
  TornadoSpec spec{"", "cost", "inner", "outer", 0.1, {{"k3", 0.2, 0.3, 1e6, 0.5}}};
  const std::string svg = render_tornado_svg(spec);
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find(">1e6<"), std::string::npos);  // a power-of-ten tick
  const std::string empty = render_tornado_svg(TornadoSpec{});
  EXPECT_EQ(xml_problem(empty), "");
  EXPECT_EQ(count(empty, "class=\"bar-inner\""), 0u);
}

}  // namespace
}  // namespace decotune::cli
