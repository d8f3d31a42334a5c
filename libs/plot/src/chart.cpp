#include "armstack/plot/chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "armstack/plot/downsample.hpp"
#include "armstack/plot/ticks.hpp"
#include "armstack/plot/xml.hpp"

namespace armstack::plot {

namespace {

constexpr double kLeft = 84.0;  // room for tick labels and the rotated y label
constexpr double kRight = 24.0;
constexpr double kTickFont = 11.0;
constexpr double kLegendFont = 11.5;
constexpr const char* kFontFamily = "DejaVu Sans, Helvetica, Arial, sans-serif";

// A pixel coordinate: one decimal, no "-0", no trailing ".0".
std::string num(double v) {
  v = std::clamp(v, -1e6, 1e6);
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  std::string s = b;
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  if (s == "-0") s = "0";
  return s;
}

// An opacity or other small fraction.
std::string frac(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", std::clamp(v, 0.0, 1.0));
  return b;
}

const char* dash_array(Dash dash) {
  switch (dash) {
    case Dash::dashed:
      return "7 4";
    case Dash::dotted:
      return "1.5 3";
    case Dash::dash_dot:
      return "8 3 1.5 3";
    case Dash::solid:
      break;
  }
  return nullptr;
}

std::string stroke(const Style& s) {
  std::string a = " stroke=\"" + xml_escape(s.color) + "\" stroke-width=\"" + num(s.width) + "\"";
  if (const char* d = dash_array(s.dash)) a += std::string(" stroke-dasharray=\"") + d + "\"";
  if (s.dash == Dash::dotted) a += " stroke-linecap=\"round\"";
  return a;
}

struct Scale {
  double lo, hi, p0, p1;
  [[nodiscard]] double operator()(double v) const { return p0 + (v - lo) / (hi - lo) * (p1 - p0); }
};

std::vector<std::string> wrap(const std::string& text, double max_px, double font_px) {
  std::vector<std::string> lines;
  std::string line, word;
  auto flush_word = [&] {
    if (word.empty()) return;
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && text_width(candidate, font_px) > max_px) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
    word.clear();
  };
  for (char c : text) {
    if (c == ' ' || c == '\n') {
      flush_word();
      if (c == '\n') {
        lines.push_back(line);
        line.clear();
      }
    } else {
      word += c;
    }
  }
  flush_word();
  if (!line.empty()) lines.push_back(line);
  return lines;
}

struct LegendItem {
  enum Kind { line, box } kind = line;
  Style style;
  std::string fill;
  double opacity = 1.0;
  std::string label;
  [[nodiscard]] double width() const { return 22.0 + 5.0 + text_width(label, kLegendFont) + 16.0; }
};

// Legend rows, right-aligned; the first row shares the title's line when it fits.
struct LegendLayout {
  std::vector<std::vector<const LegendItem*>> rows;
  bool first_row_beside_title = true;
};

LegendLayout layout_legend(const std::vector<LegendItem>& items, double title_px, double plot_w) {
  LegendLayout layout;
  std::vector<const LegendItem*> row;
  double row_w = 0.0;
  for (const auto& item : items) {
    const double limit = layout.rows.empty() ? plot_w - title_px - 24.0 : plot_w;
    if (!row.empty() && row_w + item.width() > limit) {
      layout.rows.push_back(row);
      row.clear();
      row_w = 0.0;
    }
    row.push_back(&item);
    row_w += item.width();
  }
  if (!row.empty()) layout.rows.push_back(row);
  if (!layout.rows.empty()) {
    double first_w = 0.0;
    for (const auto* i : layout.rows.front()) first_w += i->width();
    layout.first_row_beside_title = first_w <= plot_w - title_px - 24.0;
  }
  return layout;
}

void finite_range(const std::vector<double>& x, const std::vector<double>& y, double x_lo,
                  double x_hi, double& lo, double& hi) {
  const size_t n = std::min(x.size(), y.size());
  for (size_t i = 0; i < n; ++i) {
    if (x[i] < x_lo || x[i] > x_hi || !std::isfinite(y[i])) continue;
    lo = std::min(lo, y[i]);
    hi = std::max(hi, y[i]);
  }
}

std::vector<Interval> merged(std::vector<Interval> intervals, double x_lo, double x_hi,
                             double min_gap) {
  for (auto& i : intervals) {
    if (i.x1 < i.x0) std::swap(i.x0, i.x1);
  }
  std::sort(intervals.begin(), intervals.end(),
            [](const Interval& a, const Interval& b) { return a.x0 < b.x0; });
  std::vector<Interval> out;
  for (const auto& i : intervals) {
    if (!std::isfinite(i.x0) || !std::isfinite(i.x1) || i.x1 < x_lo || i.x0 > x_hi) continue;
    const Interval clipped{std::max(i.x0, x_lo), std::min(i.x1, x_hi)};
    if (!out.empty() && clipped.x0 - out.back().x1 < min_gap) {
      out.back().x1 = std::max(out.back().x1, clipped.x1);
    } else {
      out.push_back(clipped);
    }
  }
  return out;
}

class Writer {
 public:
  void text(double x, double y, const std::string& s, double size, const char* anchor = "start",
            const char* fill = "#333333", const char* extra = "") {
    out_ += "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" font-size=\"" + num(size) +
            "\" text-anchor=\"" + anchor + "\" fill=\"" + fill + "\"" + extra + ">" +
            xml_escape(s) + "</text>\n";
  }
  void line(double x0, double y0, double x1, double y1, const std::string& attrs) {
    out_ += "<line x1=\"" + num(x0) + "\" y1=\"" + num(y0) + "\" x2=\"" + num(x1) + "\" y2=\"" +
            num(y1) + "\"" + attrs + "/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& attrs) {
    out_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::max(w, 0.0)) +
            "\" height=\"" + num(std::max(h, 0.0)) + "\"" + attrs + "/>\n";
  }
  void raw(const std::string& s) { out_ += s; }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

void draw_legend_item(Writer& w, const LegendItem& item, double x, double baseline) {
  const double mid = baseline - 4.0;
  if (item.kind == LegendItem::line) {
    w.line(x, mid, x + 22.0, mid, stroke(item.style) + " fill=\"none\"");
  } else {
    w.rect(x, mid - 5.0, 22.0, 10.0,
           " fill=\"" + xml_escape(item.fill) + "\" fill-opacity=\"" + frac(item.opacity) + "\"");
  }
  w.text(x + 27.0, baseline, item.label, kLegendFont, "start", "#222222");
}

}  // namespace

const std::string& palette(std::size_t i) {
  static const std::vector<std::string> colours = {"#0072B2", "#D55E00", "#009E73",
                                                   "#CC79A7", "#E69F00", "#56B4E9"};
  return colours[i % colours.size()];
}

double text_width(const std::string& text, double font_px) {
  // Advance widths of DejaVu Sans in em (the first family asked for); other
  // sans fonts are a little narrower, so the estimate errs on the safe side.
  // kWidths[c - ' '] for the printable ASCII characters, in code order.
  static constexpr double kWidths[] = {
      0.318, 0.401, 0.460, 0.838, 0.636, 0.950, 0.780, 0.275, 0.390, 0.390, 0.500, 0.838,
      0.318, 0.361, 0.318, 0.337, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636,
      0.636, 0.636, 0.337, 0.337, 0.838, 0.838, 0.838, 0.531, 1.000, 0.684, 0.686, 0.698,
      0.770, 0.632, 0.575, 0.775, 0.752, 0.295, 0.295, 0.656, 0.557, 0.863, 0.748, 0.787,
      0.603, 0.787, 0.695, 0.635, 0.611, 0.732, 0.684, 0.989, 0.685, 0.611, 0.685, 0.390,
      0.337, 0.390, 0.838, 0.500, 0.500, 0.613, 0.635, 0.550, 0.635, 0.615, 0.352, 0.635,
      0.634, 0.278, 0.278, 0.579, 0.278, 0.974, 0.634, 0.612, 0.635, 0.635, 0.411, 0.521,
      0.392, 0.634, 0.592, 0.818, 0.592, 0.592, 0.525, 0.636, 0.337, 0.636, 0.838};
  static_assert(sizeof(kWidths) / sizeof(kWidths[0]) == 95);
  double em = 0.0;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7F) {
      em += kWidths[c - 0x20];
    } else if ((c & 0xC0) != 0x80 && c >= 0x80) {
      em += 0.75;  // a non-ASCII code point (Greek, minus sign, superscript...)
    }
  }
  return em * font_px;
}

std::string render_svg(const Figure& figure) {
  const double width = std::max(figure.width, 240.0);
  const double plot_x0 = kLeft, plot_x1 = width - kRight, plot_w = plot_x1 - plot_x0;
  constexpr double inf = std::numeric_limits<double>::infinity();

  // The shared x range.
  double x_lo = inf, x_hi = -inf;
  for (const auto& p : figure.panels) {
    for (const auto& s : p.series) {
      for (double x : s.x) {
        if (!std::isfinite(x)) continue;
        x_lo = std::min(x_lo, x);
        x_hi = std::max(x_hi, x);
      }
    }
  }
  if (figure.x_min) x_lo = *figure.x_min;
  if (figure.x_max) x_hi = *figure.x_max;
  if (!(x_lo < x_hi)) {
    const double c = std::isfinite(x_lo) ? x_lo : 0.0;
    x_lo = c;
    x_hi = c + 1.0;
  }
  const Ticks x_ticks = nice_ticks(x_lo, x_hi, std::max(3, int(plot_w / 85.0)), false);
  const Scale sx{x_lo, x_hi, plot_x0, plot_x1};
  const double px_in_x = (x_hi - x_lo) / plot_w;

  Writer body;
  double y = 14.0;
  body.text(16.0, y + 17.0, figure.title, 17.0, "start", "#111111", " font-weight=\"bold\"");
  y += 28.0;
  for (const auto& line : wrap(figure.caption, width - 32.0, 12.0)) {
    body.text(16.0, y + 12.0, line, 12.0, "start", "#555555");
    y += 16.0;
  }
  y += 10.0;

  for (size_t pi = 0; pi < figure.panels.size(); ++pi) {
    const Panel& panel = figure.panels[pi];
    const bool first = pi == 0;
    const bool last = pi + 1 == figure.panels.size();

    const double height = std::max(panel.height, 40.0);
    // The y range: data in view, fixed ends, lines that ask to be shown.
    double lo = inf, hi = -inf;
    for (const auto& s : panel.series) finite_range(s.x, s.y, x_lo, x_hi, lo, hi);
    const bool has_data = lo <= hi;
    for (const auto& h : panel.hlines) {
      if (h.include_in_range && std::isfinite(h.y)) {
        lo = std::min(lo, h.y);
        hi = std::max(hi, h.y);
      }
    }
    if (!(lo <= hi)) {
      lo = 0.0;
      hi = 1.0;
    }
    const double pad = 0.03 * (hi - lo);
    if (panel.y_min) {
      lo = *panel.y_min;
    } else {
      lo -= pad;
    }
    if (panel.y_max) {
      hi = *panel.y_max;
    } else {
      hi += pad;
    }
    if (hi < lo) std::swap(lo, hi);
    Ticks y_ticks = nice_ticks(lo, hi, std::max(3, int(height / 30.0)), true);
    if (panel.y_min) y_ticks.lo = std::min(y_ticks.lo, *panel.y_min);
    if (panel.y_max) y_ticks.hi = std::max(y_ticks.hi, *panel.y_max);
    // Legend entries.
    std::vector<LegendItem> items;
    for (const auto& s : panel.series) {
      if (!s.label.empty()) items.push_back({LegendItem::line, s.style, "", 1.0, s.label});
    }
    for (const auto& h : panel.hlines) {
      const bool listed = std::any_of(items.begin(), items.end(),
                                      [&](const LegendItem& i) { return i.label == h.label; });
      const bool shown = h.y >= y_ticks.lo && h.y <= y_ticks.hi;
      if (!h.label.empty() && !listed && shown) {
        items.push_back({LegendItem::line, h.style, "", 1.0, h.label});
      }
    }
    for (const auto& b : panel.bands) {
      if (!b.label.empty() && !b.intervals.empty()) {
        items.push_back({LegendItem::box, {}, b.color, std::min(1.0, b.opacity * 1.6), b.label});
      }
    }
    if (first && !figure.span_label.empty() && !figure.spans.empty()) {
      items.push_back({LegendItem::box, {}, figure.span_color, 0.55, figure.span_label});
    }
    const double title_px = text_width(panel.title, 13.0);
    const LegendLayout legend = layout_legend(items, title_px, plot_w);
    const size_t extra_rows =
        legend.rows.empty() ? 0 : legend.rows.size() - (legend.first_row_beside_title ? 1 : 0);
    const double header = 22.0 + 16.0 * double(extra_rows);

    body.text(plot_x0, y + 14.0, panel.title, 13.0, "start", "#111111", " font-weight=\"bold\"");
    for (size_t r = 0; r < legend.rows.size(); ++r) {
      const size_t line_index = r + (legend.first_row_beside_title ? 0 : 1);
      double row_w = 0.0;
      for (const auto* item : legend.rows[r]) row_w += item->width();
      double x = plot_x1 - row_w + 16.0;
      const double baseline = y + 14.0 + 16.0 * double(line_index);
      for (const auto* item : legend.rows[r]) {
        draw_legend_item(body, *item, x, baseline);
        x += item->width();
      }
    }

    const double top = y + header, bottom = top + height;

    const Scale sy{y_ticks.lo, y_ticks.hi, bottom, top};

    const std::string clip = "clip" + std::to_string(pi);
    body.raw("<clipPath id=\"" + clip + "\"><rect x=\"" + num(plot_x0) + "\" y=\"" + num(top) +
             "\" width=\"" + num(plot_w) + "\" height=\"" + num(height) + "\"/></clipPath>\n");
    body.rect(plot_x0, top, plot_w, height, " fill=\"#ffffff\"");

    // Shading: spans (goals), then bands (saturation).
    body.raw("<g clip-path=\"url(#" + clip + ")\">\n");
    for (const auto& span : merged(figure.spans, x_lo, x_hi, px_in_x)) {
      body.rect(sx(span.x0), top, std::max(sx(span.x1) - sx(span.x0), 1.0), height,
                " fill=\"" + xml_escape(figure.span_color) + "\" fill-opacity=\"0.55\"");
    }
    for (const auto& bands : panel.bands) {
      for (const auto& band : merged(bands.intervals, x_lo, x_hi, px_in_x)) {
        body.rect(sx(band.x0), top, std::max(sx(band.x1) - sx(band.x0), 1.0), height,
                  " fill=\"" + xml_escape(bands.color) + "\" fill-opacity=\"" +
                      frac(bands.opacity) + "\"");
      }
    }
    body.raw("</g>\n");

    // Gridlines and ticks.
    for (double v : y_ticks.values) {
      const double py = sy(v);
      const bool zero = v == 0.0 && y_ticks.lo < 0.0 && y_ticks.hi > 0.0;
      body.line(plot_x0, py, plot_x1, py,
                zero ? " stroke=\"#a8a8a8\" stroke-width=\"1\""
                     : " stroke=\"#e4e4e4\" stroke-width=\"1\"");
      body.line(plot_x0 - 4.0, py, plot_x0, py, " stroke=\"#666666\" stroke-width=\"1\"");
      body.text(plot_x0 - 7.0, py + 4.0, format_tick(v, y_ticks, true), kTickFont, "end");
    }
    for (double v : x_ticks.values) {
      const double px = sx(v);
      body.line(px, top, px, bottom, " stroke=\"#e4e4e4\" stroke-width=\"1\"");
      body.line(px, bottom, px, bottom + 4.0, " stroke=\"#666666\" stroke-width=\"1\"");
      if (last) body.text(px, bottom + 17.0, format_tick(v, x_ticks, true), kTickFont, "middle");
    }

    // Events (goal starts).
    double last_label_px = -inf;
    for (const auto& e : figure.events) {
      if (!std::isfinite(e.x) || e.x < x_lo || e.x > x_hi) continue;
      const double px = sx(e.x);
      body.raw("<g>");
      if (!e.tooltip.empty()) body.raw("<title>" + xml_escape(e.tooltip) + "</title>");
      body.line(px, top, px, bottom,
                " stroke=\"#5a6b80\" stroke-width=\"1\" stroke-dasharray=\"4 3\"");
      body.raw("</g>\n");
      if (first && !e.label.empty() && px - last_label_px > text_width(e.label, 10.0) + 8.0) {
        const bool room_right = px + text_width(e.label, 10.0) + 4.0 < plot_x1;
        body.text(room_right ? px + 3.0 : px - 3.0, top + 11.0, e.label, 10.0,
                  room_right ? "start" : "end", "#3d4a5c",
                  " stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" "
                  "paint-order=\"stroke\"");
        last_label_px = px;
      }
    }

    // Horizontal lines (limits; their labels are in the legend).
    for (const auto& h : panel.hlines) {
      if (!std::isfinite(h.y) || h.y < y_ticks.lo || h.y > y_ticks.hi) continue;
      const double py = sy(h.y);
      body.line(plot_x0, py, plot_x1, py, stroke(h.style));
    }

    // The series, reduced to what the pixel columns can show.
    body.raw("<g clip-path=\"url(#" + clip + ")\" fill=\"none\" stroke-linejoin=\"round\">\n");
    const auto columns = static_cast<size_t>(std::max(1.0, std::round(plot_w)));
    for (const auto& s : panel.series) {
      const auto points = downsample_minmax(s.x, s.y, x_lo, x_hi, columns);
      std::string d;
      d.reserve(points.size() * 12);
      bool pen_down = false;
      for (const auto& p : points) {
        if (!std::isfinite(p.y) || !std::isfinite(p.x)) {
          pen_down = false;
          continue;
        }
        d += pen_down ? " " : (d.empty() ? "M" : " M");
        d += num(sx(p.x)) + " " +
             num(std::clamp(sy(p.y), top - 10.0 * height, bottom + 10.0 * height));
        pen_down = true;
      }
      if (d.empty()) continue;
      body.raw("<path" + stroke(s.style) + " d=\"" + d + "\">");
      if (!s.label.empty()) body.raw("<title>" + xml_escape(s.label) + "</title>");
      body.raw("</path>\n");
    }
    body.raw("</g>\n");
    if (!has_data) {
      body.text((plot_x0 + plot_x1) / 2.0, (top + bottom) / 2.0, "no data", 13.0, "middle",
                "#999999");
    }

    body.rect(plot_x0, top, plot_w, height, " fill=\"none\" stroke=\"#8c8c8c\" stroke-width=\"1\"");
    body.text(20.0, (top + bottom) / 2.0, panel.y_label, 12.0, "middle", "#222222",
              (" transform=\"rotate(-90 20 " + num((top + bottom) / 2.0) + ")\"").c_str());

    y = bottom;
    if (last) {
      body.text((plot_x0 + plot_x1) / 2.0, bottom + 36.0, figure.x_label, 12.0, "middle",
                "#222222");
      y += 48.0;
    } else {
      y += 14.0;
    }
  }
  if (figure.panels.empty()) y += 10.0;

  std::string svg = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(width) +
         "\" height=\"" + num(y) + "\" viewBox=\"0 0 " + num(width) + " " + num(y) +
         "\" font-family=\"" + kFontFamily + "\">\n";
  svg += "<title>" + xml_escape(figure.title) + "</title>\n";
  if (!figure.caption.empty()) svg += "<desc>" + xml_escape(figure.caption) + "</desc>\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  svg += body.str();
  svg += "</svg>\n";
  return svg;
}

}  // namespace armstack::plot
