#include <gtest/gtest.h>

#include "armstack/plot/xml.hpp"

namespace armstack::plot {
namespace {

TEST(XmlEscape, EscapesMarkupQuotesAndBadBytes) {
  EXPECT_EQ(xml_escape("a<b & c>\"d\" 'e'"), "a&lt;b &amp; c&gt;&quot;d&quot; &apos;e&apos;");
  EXPECT_EQ(xml_escape("m/s\u00b2 \u03b8"), "m/s\u00b2 \u03b8");  // UTF-8 stays
  EXPECT_EQ(xml_escape(std::string("x\x01y", 3)), "x\uFFFDy");    // forbidden control char
  EXPECT_EQ(xml_escape("bad \xC3("), "bad \uFFFD(");              // broken UTF-8
  EXPECT_EQ(xml_escape("tab\there"), "tab\there");
  EXPECT_FALSE(xml_error("<t a=\"" + xml_escape("<&\"'>") + "\">" + xml_escape("</t>") + "</t>"));
}

TEST(XmlError, AcceptsWellFormedDocuments) {
  EXPECT_FALSE(
      xml_error("<?xml version=\"1.0\"?>\n<!-- c --><svg a='1' b=\"2\"><g/><text>x &amp; "
                "&#8722;1 &#x2212;</text></svg>\n"));
  EXPECT_FALSE(xml_error("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"/></head></html>"));
}

TEST(XmlError, NamesWhatIsWrongAndWhere) {
  auto e = xml_error("<svg>\n<g>\n</svg>");
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("</svg> does not match <g>"), std::string::npos) << *e;
  EXPECT_NE(e->find("line 3"), std::string::npos) << *e;
  e = xml_error("<svg><text>a < b</text></svg>");
  ASSERT_TRUE(e);
  e = xml_error("<svg><text>a & b</text></svg>");
  ASSERT_TRUE(e);
  EXPECT_NE(e->find("&"), std::string::npos) << *e;
  EXPECT_TRUE(xml_error("<svg><g></svg>"));
  EXPECT_TRUE(xml_error("<svg>"));
  EXPECT_TRUE(xml_error("<a/><b/>"));
  EXPECT_TRUE(xml_error("<a x=1/>"));
  EXPECT_TRUE(xml_error("<a x=\"1\" x=\"2\"/>"));
  EXPECT_TRUE(xml_error("<a x=\"1\"y=\"2\"/>"));
  EXPECT_TRUE(xml_error("<a>&nbsp;</a>"));
  EXPECT_TRUE(xml_error(""));
  EXPECT_TRUE(xml_error("text<a/>"));
}

}  // namespace
}  // namespace armstack::plot
