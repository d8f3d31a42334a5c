#include "armstack/plot/xml.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <set>
#include <vector>

namespace armstack::plot {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

// Length of the valid UTF-8 sequence at s[i], or 0.
size_t utf8_length(std::string_view s, size_t i) {
  const auto byte = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  size_t n;
  uint32_t cp;
  if (c < 0x80) return 1;
  if ((c & 0xE0) == 0xC0) {
    n = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    n = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    n = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  const uint32_t min_cp[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  if (cp == 0xFFFE || cp == 0xFFFF) return 0;
  return n;
}

bool is_name_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' ||
         static_cast<unsigned char>(c) >= 0x80;
}
bool is_name_char(char c) {
  return is_name_start(c) || std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '.';
}
bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

class Checker {
 public:
  explicit Checker(std::string_view doc) : doc_(doc) {}

  std::optional<std::string> run() {
    bool root_seen = false;
    while (pos_ < doc_.size()) {
      if (doc_[pos_] == '<') {
        if (starts("<?")) {
          if (!skip_past("?>")) return fail("unterminated processing instruction");
        } else if (starts("<!--")) {
          if (!skip_past("-->")) return fail("unterminated comment");
        } else if (starts("<![CDATA[")) {
          if (stack_.empty()) return fail("CDATA outside the root element");
          if (!skip_past("]]>")) return fail("unterminated CDATA section");
        } else if (starts("<!")) {
          if (root_seen || !stack_.empty()) return fail("DOCTYPE after the root element started");
          if (!skip_past(">")) return fail("unterminated DOCTYPE");
        } else if (starts("</")) {
          pos_ += 2;
          std::string name;
          if (!read_name(name)) return fail("bad end tag name");
          skip_space();
          if (pos_ >= doc_.size() || doc_[pos_] != '>') return fail("'>' expected in </" + name);
          ++pos_;
          if (stack_.empty()) return fail("end tag </" + name + "> without a start tag");
          if (stack_.back() != name) {
            return fail("end tag </" + name + "> does not match <" + stack_.back() + ">");
          }
          stack_.pop_back();
        } else {
          if (root_seen && stack_.empty()) return fail("a second root element");
          ++pos_;
          std::string name;
          if (!read_name(name)) return fail("bad start tag name");
          if (auto e = read_attributes(name)) return e;
          if (starts("/>")) {
            pos_ += 2;
          } else if (pos_ < doc_.size() && doc_[pos_] == '>') {
            ++pos_;
            stack_.push_back(name);
          } else {
            return fail("'>' expected in <" + name);
          }
          root_seen = true;
        }
      } else {
        if (stack_.empty() && !is_space(doc_[pos_])) return fail("text outside the root element");
        if (auto e = text_char()) return e;
      }
    }
    if (!stack_.empty()) return fail("<" + stack_.back() + "> is never closed");
    if (!root_seen) return fail("no root element");
    return std::nullopt;
  }

 private:
  bool starts(std::string_view s) const { return doc_.substr(pos_, s.size()) == s; }
  bool skip_past(std::string_view s) {
    const size_t found = doc_.find(s, pos_);
    if (found == std::string_view::npos) return false;
    pos_ = found + s.size();
    return true;
  }
  void skip_space() {
    while (pos_ < doc_.size() && is_space(doc_[pos_])) ++pos_;
  }
  bool read_name(std::string& name) {
    if (pos_ >= doc_.size() || !is_name_start(doc_[pos_])) return false;
    const size_t start = pos_;
    while (pos_ < doc_.size() && is_name_char(doc_[pos_])) ++pos_;
    name = std::string(doc_.substr(start, pos_ - start));
    return true;
  }
  std::optional<std::string> read_attributes(const std::string& tag) {
    std::set<std::string> seen;
    while (true) {
      const size_t before = pos_;
      skip_space();
      if (pos_ >= doc_.size()) return fail("unterminated tag <" + tag);
      if (doc_[pos_] == '>' || starts("/>")) return std::nullopt;
      if (pos_ == before) return fail("space expected between attributes in <" + tag);
      std::string name;
      if (!read_name(name)) return fail("bad attribute name in <" + tag);
      if (!seen.insert(name).second) return fail("duplicate attribute " + name + " in <" + tag);
      skip_space();
      if (pos_ >= doc_.size() || doc_[pos_] != '=') return fail("'=' expected after " + name);
      ++pos_;
      skip_space();
      if (pos_ >= doc_.size() || (doc_[pos_] != '"' && doc_[pos_] != '\'')) {
        return fail("quoted value expected for " + name);
      }
      const char quote = doc_[pos_++];
      while (pos_ < doc_.size() && doc_[pos_] != quote) {
        if (doc_[pos_] == '<') return fail("'<' in the value of " + name);
        if (auto e = text_char()) return e;
      }
      if (pos_ >= doc_.size()) return fail("unterminated value of " + name);
      ++pos_;
    }
  }
  // One character of text or attribute value (an entity, a UTF-8 sequence).
  std::optional<std::string> text_char() {
    const char c = doc_[pos_];
    if (c == '&') {
      const size_t semi = doc_.find(';', pos_);
      if (semi == std::string_view::npos || semi - pos_ > 12) return fail("bare '&'");
      const std::string_view entity = doc_.substr(pos_ + 1, semi - pos_ - 1);
      static const std::set<std::string_view> named = {"amp", "lt", "gt", "quot", "apos"};
      bool ok = named.count(entity) > 0;
      if (!ok && entity.size() >= 2 && entity[0] == '#') {
        const bool hex = entity[1] == 'x';
        const std::string_view digits = entity.substr(hex ? 2 : 1);
        ok = !digits.empty() && std::all_of(digits.begin(), digits.end(), [&](char d) {
          return hex ? std::isxdigit(static_cast<unsigned char>(d)) != 0
                     : std::isdigit(static_cast<unsigned char>(d)) != 0;
        });
      }
      if (!ok) return fail("unknown entity &" + std::string(entity) + ";");
      pos_ = semi + 1;
      return std::nullopt;
    }
    if (static_cast<unsigned char>(c) < 0x20 && !is_space(c)) return fail("control character");
    const size_t n = utf8_length(doc_, pos_);
    if (n == 0) return fail("invalid UTF-8");
    pos_ += n;
    return std::nullopt;
  }
  std::optional<std::string> fail(const std::string& what) const {
    const size_t line = 1 + static_cast<size_t>(std::count(
                                doc_.begin(), doc_.begin() + std::min(pos_, doc_.size()), '\n'));
    return "line " + std::to_string(line) + ": " + what;
  }

  std::string_view doc_;
  size_t pos_ = 0;
  std::vector<std::string> stack_;
};

}  // namespace

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    switch (c) {
      case '&':
        out += "&amp;";
        ++i;
        continue;
      case '<':
        out += "&lt;";
        ++i;
        continue;
      case '>':
        out += "&gt;";
        ++i;
        continue;
      case '"':
        out += "&quot;";
        ++i;
        continue;
      case '\'':
        out += "&apos;";
        ++i;
        continue;
      default:
        break;
    }
    if (static_cast<unsigned char>(c) < 0x20 && !is_space(c)) {
      out += kReplacement;
      ++i;
      continue;
    }
    const size_t n = utf8_length(text, i);
    if (n == 0) {
      out += kReplacement;
      ++i;
    } else {
      out += text.substr(i, n);
      i += n;
    }
  }
  return out;
}

std::optional<std::string> xml_error(std::string_view document) {
  return Checker(document).run();
}

}  // namespace armstack::plot
