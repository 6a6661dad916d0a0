#pragma once
// Line plots as standalone SVG documents, written beside the CSV traces for a simulation report
// (e.g. position error against time for several series). No dependencies: the text is built by
// hand, coordinates with 2 decimals so the files stay small.

#include <string>
#include <vector>

namespace decotune::cli {

/// One curve, in the data's own units. x and y have the same length. A NaN or infinite x or y
/// breaks the curve there: the points on either side are drawn as separate polylines.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

struct PlotSpec {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  /// Base-10 logarithmic y axis spanning whole decades, ticks at powers of ten (every decade,
  /// or every few so there are at most 9); points with y <= 0 are skipped (the curve joins
  /// their neighbours).
  bool log_y{false};
};

/// The document size and the plot area inside it, in SVG user units (pixels). The legend sits
/// to the right of the plot area.
inline constexpr double kSvgWidth = 800;
inline constexpr double kSvgHeight = 450;
inline constexpr double kPlotLeft = 70;
inline constexpr double kPlotTop = 40;
inline constexpr double kPlotWidth = 560;
inline constexpr double kPlotHeight = 355;

/// Tick values for an axis over [lo, hi]: multiples of a step of 1, 2 or 5 x 10^k, the number
/// of ticks as close to `target` as such a step allows (ties go to the tighter axis, then the
/// larger step; `target` below 2 counts as 2). The first tick is <= lo and the last >= hi, so the
/// ticks span the axis; [0, 10] with target 6 gives 0, 2, 4, 6, 8, 10. lo > hi is swapped; a
/// zero-width or nearly zero-width range (under 1e-12 relative) is widened by 10% of its magnitude
/// either side, or by 1 around 0. Non-finite lo or hi gives no ticks.
std::vector<double> nice_ticks(double lo, double hi, int target);

/// The whole SVG document, kSvgWidth x kSvgHeight, ending in "</svg>\n": title, axes with
/// nice ticks and grid lines spanning all drawable points of all series, axis labels, a legend
/// with one colour per series (a palette of 6, cycling), and the curves clipped to the plot
/// area. A segment of one point is drawn as a dot. A series of more than 2 points per pixel
/// column of the plot area is thinned to the minimum and maximum of each run of consecutive
/// points in one column, so spikes stay visible. Empty specs and series give an empty plot
/// with a default range. Text is XML-escaped. Throws std::invalid_argument, naming the series,
/// when a series' x and y lengths differ.
std::string render_svg(const PlotSpec& spec);

/// One bar of a tornado plot: the values at the small (inner) and the large (outer) change of one
/// input, below and above it. A non-finite value leaves its side out.
struct TornadoBar {
  std::string label;
  double inner_low, inner_high;  ///< e.g. the cost at -10 % and +10 %
  double outer_low, outer_high;  ///< e.g. the cost at -50 % and +50 %
};

struct TornadoSpec {
  std::string title, x_label;
  std::string inner_label, outer_label;  ///< the legend's names of the two changes
  double centre{0.0};                    ///< the value at no change: the vertical line
  std::vector<TornadoBar> bars;          ///< drawn top to bottom in this order
};

/// A tornado plot as a standalone SVG document, kSvgWidth wide and as tall as its bars need: one
/// row per bar, top to bottom in the spec's order, with its label on the left; a thin bar (class
/// "bar-outer") spanning the centre and both outer values and a thick one (class "bar-inner")
/// spanning the centre and both inner values; a vertical line at the centre, a marker at each
/// inner value ("-" side filled, "+" side open), a linear x axis with nice ticks (base-10 log when
/// every value is > 0 and they span more than two decades) and a legend. Text is XML-escaped.
std::string render_tornado_svg(const TornadoSpec& spec);

}  // namespace decotune::cli
