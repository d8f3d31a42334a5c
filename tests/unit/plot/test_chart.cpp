#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "armstack/plot/chart.hpp"
#include "armstack/plot/xml.hpp"

namespace armstack::plot {
namespace {

size_t count(const std::string& haystack, const std::string& needle) {
  size_t n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

Figure two_panel_figure(size_t samples) {
  Figure f;
  f.title = "Joint <angles> & \"rates\"";
  f.caption =
      "Reference dashed, measured solid. A long caption that has to wrap over more than one "
      "line because it explains how the values were computed from the recorded log, "
      "which is what a reader of the figure wants to know before trusting it.";
  Panel a;
  a.title = "joint 0 · base_yaw";
  a.y_label = "q (rad)";
  Series measured{"measured", {}, {}, {palette(0), Dash::solid, 1.5}};
  Series reference{"reference", {}, {}, {kReferenceColor, Dash::dashed, 1.3}};
  for (size_t i = 0; i < samples; ++i) {
    const double t = double(i) * 1e-3;
    reference.x.push_back(t);
    reference.y.push_back(std::sin(t));
    measured.x.push_back(t);
    measured.y.push_back(std::sin(t - 0.01));
  }
  a.series = {measured, reference};
  a.bands.push_back({"saturated", "#D55E00", 0.18, {{0.1, 0.2}, {0.2001, 0.3}, {1.0, 1.1}}});
  a.hlines.push_back({0.9, "limit \u00b10.9", {}, false});
  a.hlines.push_back({-0.9, "limit \u00b10.9", {}, false});
  Panel b;
  b.title = "empty";
  b.y_label = "nothing (1)";
  b.series.push_back({"x<y", {0.0, 1.0}, {std::nan(""), std::nan("")}, {}});
  f.panels = {a, b};
  f.events = {{0.5, "goal 1", "goal id 1234"}, {0.5001, "goal 2", "too close to label"}};
  f.spans = {{0.5, 1.5}};
  f.span_label = "goal active";
  return f;
}

TEST(Chart, IsWellFormedSvgWithTitlesLegendAndEscapedText) {
  const std::string svg = render_svg(two_panel_figure(2000));
  EXPECT_EQ(xml_error(svg), std::nullopt);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  EXPECT_NE(svg.find("<title>Joint &lt;angles&gt; &amp; &quot;rates&quot;</title>"),
            std::string::npos);
  EXPECT_NE(svg.find(">x&lt;y</text>"), std::string::npos);  // a legend entry, escaped
  EXPECT_NE(svg.find(">measured</text>"), std::string::npos);
  EXPECT_NE(svg.find(">reference</text>"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray=\"7 4\""), std::string::npos);  // the dashed reference
  EXPECT_NE(svg.find(">saturated</text>"), std::string::npos);
  EXPECT_NE(svg.find(">goal active</text>"), std::string::npos);
  EXPECT_NE(svg.find(">goal 1</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">goal 2</text>"), std::string::npos);  // would overlap goal 1
  EXPECT_NE(svg.find("<title>goal id 1234</title>"), std::string::npos);
  EXPECT_EQ(count(svg, ">limit \u00b10.9</text>"), 1u);  // one legend entry for both lines
  EXPECT_NE(svg.find(">no data</text>"), std::string::npos);
  EXPECT_NE(svg.find(">time (s)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">q (rad)</text>"), std::string::npos);
  EXPECT_EQ(count(svg, "<clipPath"), 2u);
  EXPECT_EQ(count(svg, "<path"), 2u);  // the all-NaN series draws nothing
  // Two saturation intervals closer than a pixel are merged: two bands in all.
  EXPECT_EQ(count(svg, "fill=\"#D55E00\" fill-opacity=\"0.18\""), 2u);
}

TEST(Chart, LongRunsStaySmall) {
  const std::string small = render_svg(two_panel_figure(2000));
  const std::string large = render_svg(two_panel_figure(600000));  // 10 min at 1 kHz
  EXPECT_EQ(xml_error(large), std::nullopt);
  EXPECT_LT(large.size(), 400000u);
  EXPECT_LT(large.size(), 4 * small.size());
}

TEST(Chart, DegenerateFiguresAreStillWellFormed) {
  Figure empty;
  empty.title = "nothing";
  EXPECT_EQ(xml_error(render_svg(empty)), std::nullopt);
  Figure flat;
  flat.panels.push_back({});
  flat.panels[0].series.push_back({"c", {1.0}, {2.0}, {}});
  EXPECT_EQ(xml_error(render_svg(flat)), std::nullopt);
  Figure fixed = two_panel_figure(100);
  fixed.panels[0].y_min = 0.0;
  fixed.x_min = 0.02;
  fixed.x_max = 0.05;
  EXPECT_EQ(xml_error(render_svg(fixed)), std::nullopt);
}

TEST(Chart, TextWidthCountsCodePointsAndKnowsWideLetters) {
  EXPECT_DOUBLE_EQ(text_width("\u03b8\u00b2", 10), 2 * text_width("\u03b8", 10));
  EXPECT_GT(text_width("mmm", 10), 2 * text_width("iii", 10));
  EXPECT_DOUBLE_EQ(text_width("ab", 20), 2 * text_width("ab", 10));
}

}  // namespace
}  // namespace armstack::plot
