#pragma once
// Multi-panel time-series figures as standalone SVG: panels stacked on one
// shared x axis, each with nice ticks, gridlines, a legend and a y label with
// its unit; shaded spans and labelled event lines across all panels; shaded
// bands per panel (e.g. where an output saturated); long series reduced to
// min/max per pixel column so spikes stay visible.
#include <optional>
#include <string>
#include <vector>

namespace armstack::plot {

enum class Dash { solid, dashed, dotted, dash_dot };

struct Style {
  std::string color = "#0072B2";
  Dash dash = Dash::solid;
  double width = 1.5;  // px
};

// Colour i (cycling) of a colour-blind-safe palette (Okabe-Ito, without the
// yellow that vanishes on white).
const std::string& palette(std::size_t i);
// Dark grey for references drawn dashed over the coloured measured series.
inline const std::string kReferenceColor = "#222222";

struct Series {
  std::string label;         // legend text; empty = not in the legend
  std::vector<double> x, y;  // x non-decreasing; NaN in y breaks the line
  Style style;
};

struct Interval {
  double x0 = 0.0;
  double x1 = 0.0;
};

// Shaded x intervals of one panel, e.g. where a controller saturated.
struct Bands {
  std::string label;
  std::string color = "#D55E00";
  double opacity = 0.18;
  std::vector<Interval> intervals;  // merged when closer than a pixel
};

// A horizontal line, e.g. a limit.
struct HLine {
  double y = 0.0;
  std::string label;  // legend entry; lines with the same label share one
  Style style{"#888888", Dash::dashed, 1.0};
  bool include_in_range = false;  // widen the y range to show it
};

struct Panel {
  std::string title;    // left, above the plot area
  std::string y_label;  // with its unit, e.g. "x (m)"
  std::vector<Series> series;
  std::vector<Bands> bands;
  std::vector<HLine> hlines;
  std::optional<double> y_min, y_max;  // fixed ends of the y range (e.g. 0 for |v|)
  double height = 170.0;               // of the plot area, px
};

// A vertical line across every panel, labelled at the top of the first.
struct Event {
  double x = 0.0;
  std::string label;    // short, e.g. "goal 2"
  std::string tooltip;  // <title> of the line, e.g. the full goal id
};

struct Figure {
  std::string title;
  std::string caption;  // wrapped under the title
  std::string x_label = "time (s)";
  std::vector<Panel> panels;
  std::vector<Event> events;
  std::vector<Interval> spans;  // shaded behind every panel
  std::string span_label;       // legend entry of the spans (first panel)
  std::string span_color = "#DCE8F5";
  std::optional<double> x_min, x_max;  // default: the extent of the data
  double width = 960.0;                // px
};

// The figure as a standalone SVG 1.1 document (UTF-8, XML-escaped text).
std::string render_svg(const Figure& figure);

// Rough width of `text` in px at `font_px` (for layout; counts code points).
double text_width(const std::string& text, double font_px);

}  // namespace armstack::plot
