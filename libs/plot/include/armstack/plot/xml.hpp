#pragma once
// XML text and attribute escaping, and a small well-formedness check (for
// tests and for checking a document before it is written).
#include <optional>
#include <string>
#include <string_view>

namespace armstack::plot {

// `text` made safe as XML character data or a quoted attribute value:
// & < > " ' become entities; control characters that XML 1.0 forbids and
// malformed UTF-8 bytes become U+FFFD.
std::string xml_escape(std::string_view text);

// nullopt when `document` is well-formed XML (prolog, comments, a DOCTYPE,
// one root element, matching tags, quoted attributes without '<', no
// duplicate attributes, known or numeric entities only); otherwise what is
// wrong and at which line.
std::optional<std::string> xml_error(std::string_view document);

}  // namespace armstack::plot
