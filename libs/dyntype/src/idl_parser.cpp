#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"

namespace armstack::dyntype {

namespace {

__extension__ typedef __int128 Int;  // holds every int64 and uint64 value

enum class Tok { identifier, integer, floating, string, character, punct, end };

struct Token {
  Tok kind = Tok::end;
  std::string text;  // identifier, punctuation, decoded string/char literal
  uint64_t integer = 0;
  double floating = 0;
  int line = 1;
  int column = 1;
};

std::string describe(const Token& t) {
  switch (t.kind) {
    case Tok::identifier:
      return "'" + t.text + "'";
    case Tok::integer:
      return "integer " + t.text;
    case Tok::floating:
      return "number " + t.text;
    case Tok::string:
      return "a string literal";
    case Tok::character:
      return "a character literal";
    case Tok::punct:
      return "'" + t.text + "'";
    case Tok::end:
      return "the end of the text";
  }
  return "?";
}

class Lexer {
 public:
  explicit Lexer(std::string_view text) : s_(text) {}

  Token next() {
    skip_space_and_comments();
    Token t;
    t.line = line_;
    t.column = column_;
    if (pos_ >= s_.size()) return t;
    const char c = s_[pos_];
    if (is_alpha(c) || c == '_') {
      const size_t start = pos_;
      while (pos_ < s_.size() && (is_alnum(s_[pos_]) || s_[pos_] == '_')) advance();
      t.kind = Tok::identifier;
      t.text = std::string(s_.substr(start, pos_ - start));
      return t;
    }
    if (is_digit(c) || (c == '.' && pos_ + 1 < s_.size() && is_digit(s_[pos_ + 1]))) {
      return number(t);
    }
    if (c == '"') return string_literal(t);
    if (c == '\'') return char_literal(t);
    if (c == ':' && pos_ + 1 < s_.size() && s_[pos_ + 1] == ':') {
      advance();
      advance();
      t.kind = Tok::punct;
      t.text = "::";
      return t;
    }
    static constexpr std::string_view kPunct = "{}()[]<>;,:=@+-*/%~&|^";
    if (kPunct.find(c) != std::string_view::npos) {
      advance();
      t.kind = Tok::punct;
      t.text = std::string(1, c);
      return t;
    }
    throw ParseError(line_, column_, std::string("unexpected character '") + c + "'");
  }

 private:
  static bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
  static bool is_digit(char c) { return c >= '0' && c <= '9'; }
  static bool is_alnum(char c) { return is_alpha(c) || is_digit(c); }
  static bool is_hex(char c) {
    return is_digit(c) || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
  }

  void advance() {
    if (s_[pos_] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
    ++pos_;
  }

  void skip_space_and_comments() {
    bool line_start = column_ == 1;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '\n') {
        advance();
        line_start = true;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
        advance();
      } else if (c == '#' && line_start) {
        // Preprocessor directives (#include, #pragma) carry no types here.
        while (pos_ < s_.size() && s_[pos_] != '\n') advance();
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '/') {
        while (pos_ < s_.size() && s_[pos_] != '\n') advance();
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '*') {
        const int line = line_, column = column_;
        advance();
        advance();
        for (;;) {
          if (pos_ + 1 >= s_.size()) throw ParseError(line, column, "unterminated /* comment");
          if (s_[pos_] == '*' && s_[pos_ + 1] == '/') {
            advance();
            advance();
            break;
          }
          advance();
        }
        line_start = false;
      } else {
        return;
      }
    }
  }

  Token number(Token& t) {
    const size_t start = pos_;
    if (s_[pos_] == '0' && pos_ + 1 < s_.size() && (s_[pos_ + 1] == 'x' || s_[pos_ + 1] == 'X')) {
      advance();
      advance();
      const size_t digits = pos_;
      while (pos_ < s_.size() && is_hex(s_[pos_])) advance();
      if (pos_ == digits) throw ParseError(t.line, t.column, "expected hex digits after 0x");
      return integer(t, start, digits, 16);
    }
    bool is_float = false;
    while (pos_ < s_.size() && is_digit(s_[pos_])) advance();
    if (pos_ < s_.size() && s_[pos_] == '.') {
      is_float = true;
      advance();
      while (pos_ < s_.size() && is_digit(s_[pos_])) advance();
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      is_float = true;
      advance();
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-')) advance();
      const size_t digits = pos_;
      while (pos_ < s_.size() && is_digit(s_[pos_])) advance();
      if (pos_ == digits) throw ParseError(t.line, t.column, "expected an exponent");
    }
    if (is_float) {
      t.kind = Tok::floating;
      t.text = std::string(s_.substr(start, pos_ - start));
      t.floating = std::strtod(t.text.c_str(), nullptr);
      // IDL's fixed-point 'd' suffix is not supported; a trailing d/D/f is eaten.
      if (pos_ < s_.size() && (s_[pos_] == 'd' || s_[pos_] == 'D')) advance();
      return t;
    }
    const bool octal = s_[start] == '0' && pos_ - start > 1;
    return integer(t, start, octal ? start + 1 : start, octal ? 8 : 10);
  }

  Token integer(Token& t, size_t start, size_t digits, int base) {
    t.kind = Tok::integer;
    t.text = std::string(s_.substr(start, pos_ - start));
    uint64_t v = 0;
    for (size_t i = digits; i < pos_; ++i) {
      const char c = s_[i];
      const unsigned d = is_digit(c) ? static_cast<unsigned>(c - '0')
                                     : static_cast<unsigned>((c | 0x20) - 'a' + 10);
      if (d >= static_cast<unsigned>(base)) {
        throw ParseError(t.line, t.column, "bad digit in integer " + t.text);
      }
      if (v > (std::numeric_limits<uint64_t>::max() - d) / static_cast<uint64_t>(base)) {
        throw ParseError(t.line, t.column, "integer " + t.text + " does not fit 64 bits");
      }
      v = v * static_cast<uint64_t>(base) + d;
    }
    t.integer = v;
    if (pos_ < s_.size() && (is_alpha(s_[pos_]) || s_[pos_] == '_')) {
      throw ParseError(line_, column_, "unexpected character after integer " + t.text);
    }
    return t;
  }

  char escape(const Token& t) {
    if (pos_ >= s_.size()) throw ParseError(t.line, t.column, "unterminated literal");
    const char c = s_[pos_];
    advance();
    switch (c) {
      case 'n':
        return '\n';
      case 't':
        return '\t';
      case 'r':
        return '\r';
      case 'v':
        return '\v';
      case 'b':
        return '\b';
      case 'f':
        return '\f';
      case 'a':
        return '\a';
      case '0':
      case '1':
      case '2':
      case '3':
      case '4':
      case '5':
      case '6':
      case '7': {
        unsigned v = static_cast<unsigned>(c - '0');
        for (int i = 0; i < 2 && pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '7'; ++i) {
          v = v * 8 + static_cast<unsigned>(s_[pos_] - '0');
          advance();
        }
        return static_cast<char>(v & 0xffu);
      }
      case 'x': {
        unsigned v = 0;
        int n = 0;
        for (; n < 2 && pos_ < s_.size() && is_hex(s_[pos_]); ++n) {
          const char h = s_[pos_];
          v = v * 16 + (is_digit(h) ? static_cast<unsigned>(h - '0')
                                    : static_cast<unsigned>((h | 0x20) - 'a' + 10));
          advance();
        }
        if (n == 0) throw ParseError(line_, column_, "expected hex digits after \\x");
        return static_cast<char>(v);
      }
      default:
        return c;  // \\ \" \' \?
    }
  }

  Token string_literal(Token& t) {
    advance();
    t.kind = Tok::string;
    for (;;) {
      if (pos_ >= s_.size() || s_[pos_] == '\n') {
        throw ParseError(t.line, t.column, "unterminated string literal");
      }
      const char c = s_[pos_];
      advance();
      if (c == '"') return t;
      t.text += c == '\\' ? escape(t) : c;
    }
  }

  Token char_literal(Token& t) {
    advance();
    t.kind = Tok::character;
    if (pos_ >= s_.size()) throw ParseError(t.line, t.column, "unterminated character literal");
    const char c = s_[pos_];
    advance();
    t.text = std::string(1, c == '\\' ? escape(t) : c);
    if (pos_ >= s_.size() || s_[pos_] != '\'') {
      throw ParseError(t.line, t.column, "expected ' to end the character literal");
    }
    advance();
    return t;
  }

  std::string_view s_;
  size_t pos_ = 0;
  int line_ = 1;
  int column_ = 1;
};

// A constant expression's value.
struct Value {
  enum class Kind { integer, floating, boolean, string } kind = Kind::integer;
  Int i = 0;
  double d = 0;
  bool b = false;
  std::string s;
};

struct Annotations {
  std::optional<Extensibility> extensibility;
  bool key = false;
  std::optional<Int> value;
  std::optional<Int> bit_bound;
};

bool is_integer(Primitive p) {
  return p != Primitive::boolean && p != Primitive::float32 && p != Primitive::float64;
}

std::pair<Int, Int> integer_range(Primitive p) {
  switch (p) {
    case Primitive::octet:
    case Primitive::uint8:
      return {0, 255};
    case Primitive::int8:
    case Primitive::char8:
      return {-128, 255};  // char literals are bytes either way
    case Primitive::int16:
      return {-32768, 32767};
    case Primitive::uint16:
      return {0, 65535};
    case Primitive::int32:
      return {std::numeric_limits<int32_t>::min(), 2147483647};
    case Primitive::uint32:
      return {0, 4294967295u};
    case Primitive::int64:
      return {std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max()};
    default:
      return {0, static_cast<Int>(std::numeric_limits<uint64_t>::max())};
  }
}

bool is_signed(Primitive p) {
  return p == Primitive::int8 || p == Primitive::char8 || p == Primitive::int16 ||
         p == Primitive::int32 || p == Primitive::int64;
}

class Parser {
 public:
  Parser(std::string_view text, const ParseOptions& options) : lexer_(text), options_(options) {
    tok_ = lexer_.next();
  }

  TypeLibrary run() {
    try {
      while (tok_.kind != Tok::end) definition();
    } catch (const ParseError&) {
      throw;
    } catch (const Error& e) {  // from the library (e.g. a typedef of an undefined struct)
      fail(tok_, e.what());
    }
    if (!options_.top_level.empty()) {
      std::string top = options_.top_level;
      if (top.rfind("::", 0) == 0) top.erase(0, 2);
      const TypeDef* def = lib_.find(top);
      if (def == nullptr || !std::holds_alternative<StructType>(*def)) {
        throw ParseError(tok_.line, tok_.column,
                         "the text defines no struct " + options_.top_level);
      }
      lib_.top_level = top;
    } else {
      if (last_struct_.empty()) throw ParseError(tok_.line, tok_.column, "the text has no struct");
      lib_.top_level = last_struct_;
    }
    for (const auto& name : forward_) {
      if (lib_.find(name) == nullptr) {
        throw ParseError(tok_.line, tok_.column, "struct " + name + " is declared but not defined");
      }
    }
    lib_.validate();
    return std::move(lib_);
  }

 private:
  // --- tokens ---------------------------------------------------------------

  [[noreturn]] void fail(const Token& at, const std::string& message) const {
    throw ParseError(at.line, at.column, message);
  }
  [[noreturn]] void expected(const std::string& what) const {
    fail(tok_, "expected " + what + ", got " + describe(tok_));
  }

  bool is(std::string_view text) const {
    return (tok_.kind == Tok::punct || tok_.kind == Tok::identifier) && tok_.text == text;
  }
  bool accept(std::string_view text) {
    if (!is(text)) return false;
    tok_ = lexer_.next();
    return true;
  }
  void expect(std::string_view text, const std::string& context) {
    if (!accept(text)) expected("'" + std::string(text) + "' " + context);
  }
  Token take() {
    Token t = std::move(tok_);
    tok_ = lexer_.next();
    return t;
  }
  std::string identifier(const std::string& what) {
    if (tok_.kind != Tok::identifier || is_keyword(tok_.text)) expected(what);
    return take().text;
  }

  static bool is_keyword(const std::string& s) {
    static const std::set<std::string, std::less<>> kKeywords = {
        "module",  "struct",   "enum",     "typedef", "const",     "union", "switch", "case",
        "default", "sequence", "string",   "wstring", "boolean",   "octet", "char",   "wchar",
        "short",   "long",     "unsigned", "float",   "double",    "int8",  "uint8",  "int16",
        "uint16",  "int32",    "uint32",   "int64",   "uint64",    "TRUE",  "FALSE",  "map",
        "fixed",   "any",      "bitmask",  "bitset",  "interface", "native"};
    return kKeywords.count(s) != 0;
  }

  std::string scoped(const std::string& local) const {
    std::string s;
    for (const auto& part : scope_) s += part + "::";
    return s + local;
  }

  // --- definitions ----------------------------------------------------------

  void definition() {
    const Annotations ann = annotations();
    const Token start = tok_;
    if (accept("module")) {
      module_dcl();
    } else if (accept("struct")) {
      struct_dcl(ann, start);
    } else if (accept("enum")) {
      enum_dcl(ann);
    } else if (accept("typedef")) {
      typedef_dcl();
    } else if (accept("const")) {
      const_dcl();
    } else if (is("union") || is("bitmask") || is("bitset") || is("interface") || is("native") ||
               is("exception")) {
      fail(tok_, tok_.text + " is not supported");
    } else {
      expected("a definition (module, struct, enum, typedef or const)");
    }
    expect(";", "after the definition");
  }

  void module_dcl() {
    scope_.push_back(identifier("a module name"));
    expect("{", "to open the module");
    if (is("}")) expected("a definition in the module");
    while (!is("}")) {
      if (tok_.kind == Tok::end) expected("'}' to close module " + scoped(""));
      definition();
    }
    take();
    scope_.pop_back();
  }

  void struct_dcl(const Annotations& ann, const Token& start) {
    const Token name_tok = tok_;
    StructType s;
    s.name = scoped(identifier("a struct name"));
    if (is(";")) {  // forward declaration
      forward_.insert(s.name);
      return;
    }
    s.extensibility = ann.extensibility.value_or(options_.default_extensibility);
    if (accept(":")) {
      const Token base_tok = tok_;
      const TypeRef base = type_name();
      if (lib_.find(base.name()) == nullptr) fail(base_tok, base.name() + " is not defined yet");
      const TypeRef& resolved = lib_.resolve(base);
      const TypeDef* def =
          resolved.kind() == TypeRef::Kind::named ? lib_.find(resolved.name()) : nullptr;
      const auto* b = def == nullptr ? nullptr : std::get_if<StructType>(def);
      if (b == nullptr) fail(base_tok, base.name() + " is not a defined struct");
      s.members = b->members;
    }
    expect("{", "to open struct " + s.name);
    while (!accept("}")) {
      if (tok_.kind == Tok::end) expected("'}' to close struct " + s.name);
      member(s);
    }
    if (s.members.empty()) fail(name_tok, "struct " + s.name + " has no members");
    define(StructType(s), start);
    last_struct_ = s.name;
  }

  void member(StructType& s) {
    const Annotations ann = annotations();
    const TypeRef type = type_spec();
    do {
      const Token name_tok = tok_;
      const std::string name = identifier("a member name");
      for (const auto& m : s.members) {
        if (m.name == name) fail(name_tok, "struct " + s.name + " has two members named " + name);
      }
      s.members.push_back(Member{name, array_dims(type), ann.key});
    } while (accept(","));
    expect(";", "after the member");
  }

  TypeRef array_dims(const TypeRef& type) {
    std::vector<uint32_t> dims;
    while (accept("[")) {
      dims.push_back(positive_u32("an array size"));
      expect("]", "after the array size");
    }
    return dims.empty() ? type : TypeRef::array(type, std::move(dims));
  }

  void enum_dcl(const Annotations& ann) {
    const Token start = tok_;
    EnumType e;
    e.name = scoped(identifier("an enum name"));
    if (ann.bit_bound) {
      if (*ann.bit_bound < 1 || *ann.bit_bound > 32) fail(start, "@bit_bound must be 1..32");
      e.bit_bound = static_cast<uint16_t>(*ann.bit_bound);
    }
    expect("{", "to open enum " + e.name);
    Int next = 0;
    do {
      const Annotations lit = annotations();
      const Token name_tok = tok_;
      Enumerator en;
      en.name = identifier("an enumerator name");
      const Int v = lit.value.value_or(next);
      if (v < std::numeric_limits<int32_t>::min() || v > std::numeric_limits<int32_t>::max()) {
        fail(name_tok, "enumerator value does not fit int32");
      }
      en.value = static_cast<int32_t>(v);
      for (const auto& other : e.enumerators) {
        if (other.name == en.name) fail(name_tok, "enum " + e.name + " repeats " + en.name);
      }
      e.enumerators.push_back(std::move(en));
      next = v + 1;
    } while (accept(","));
    expect("}", "after the enumerators (no trailing comma)");
    define(std::move(e), start);
  }

  void typedef_dcl() {
    const TypeRef type = type_spec();
    do {
      const Token name_tok = tok_;
      AliasType a;
      a.name = scoped(identifier("a typedef name"));
      a.type = array_dims(type);
      define(std::move(a), name_tok);
    } while (accept(","));
  }

  void const_dcl() {
    const Token type_tok = tok_;
    const TypeRef declared = type_spec();
    const TypeRef& type = lib_.resolve(declared);
    const Token name_tok = tok_;
    Constant c;
    c.name = scoped(identifier("a constant name"));
    c.type = declared;
    expect("=", "after the constant name");
    const Token value_tok = tok_;
    const Value v = expression();
    if (type.kind() == TypeRef::Kind::string) {
      if (v.kind != Value::Kind::string) fail(value_tok, "expected a string value");
      if (type.bound() != 0 && v.s.size() > type.bound()) fail(value_tok, "string exceeds bound");
      c.value = v.s;
    } else if (type.kind() != TypeRef::Kind::primitive) {
      fail(type_tok, "constants of type " + type.to_string() + " are not supported");
    } else if (type.primitive_kind() == Primitive::boolean) {
      if (v.kind != Value::Kind::boolean) fail(value_tok, "expected TRUE or FALSE");
      c.value = v.b;
    } else if (is_integer(type.primitive_kind())) {
      if (v.kind != Value::Kind::integer) fail(value_tok, "expected an integer value");
      const auto [lo, hi] = integer_range(type.primitive_kind());
      if (v.i < lo || v.i > hi) fail(value_tok, "value out of range for " + type.to_string());
      if (is_signed(type.primitive_kind())) {
        c.value = static_cast<int64_t>(v.i);
      } else {
        c.value = static_cast<uint64_t>(v.i);
      }
    } else {
      if (v.kind == Value::Kind::integer) {
        c.value = static_cast<double>(v.i);
      } else if (v.kind == Value::Kind::floating) {
        c.value = v.d;
      } else {
        fail(value_tok, "expected a number");
      }
    }
    try {
      lib_.add(std::move(c));
    } catch (const Error& e) {
      fail(name_tok, e.what());
    }
  }

  void define(TypeDef def, const Token& at) {
    try {
      lib_.add(std::move(def));
    } catch (const Error& e) {
      fail(at, e.what());
    }
  }

  // --- annotations ----------------------------------------------------------

  Annotations annotations() {
    Annotations a;
    while (is("@")) {
      const Token at = take();
      std::string name = identifier("an annotation name");
      while (accept("::")) name = identifier("an annotation name");  // @::idl::key
      if (name == "final" || name == "appendable" || name == "mutable") {
        a.extensibility = name == "final"        ? Extensibility::final_
                          : name == "appendable" ? Extensibility::appendable
                                                 : Extensibility::mutable_;
        skip_params();
      } else if (name == "extensibility") {
        expect("(", "after @extensibility");
        const Token kind = tok_;
        const std::string k = identifier("FINAL, APPENDABLE or MUTABLE");
        if (k == "FINAL") {
          a.extensibility = Extensibility::final_;
        } else if (k == "APPENDABLE") {
          a.extensibility = Extensibility::appendable;
        } else if (k == "MUTABLE") {
          a.extensibility = Extensibility::mutable_;
        } else {
          fail(kind, "expected FINAL, APPENDABLE or MUTABLE, got '" + k + "'");
        }
        expect(")", "after the extensibility kind");
      } else if (name == "key") {
        a.key = true;
        if (accept("(")) {
          const Value v = expression();
          if (v.kind != Value::Kind::boolean) fail(at, "@key takes TRUE or FALSE");
          a.key = v.b;
          expect(")", "after the @key value");
        }
      } else if (name == "value" || name == "bit_bound") {
        expect("(", "after @" + name);
        const Token vt = tok_;
        const Value v = expression();
        if (v.kind != Value::Kind::integer) fail(vt, "@" + name + " takes an integer");
        (name == "value" ? a.value : a.bit_bound) = v.i;
        expect(")", "after the @" + name + " value");
      } else if (name == "optional") {
        fail(at, "@optional members are not supported");
      } else {
        skip_params();  // @topic, @nested, @unit, @default, @id, ...: no effect on the layout
      }
    }
    return a;
  }

  void skip_params() {
    if (!is("(")) return;
    const Token open = take();
    int depth = 1;
    while (depth > 0) {
      if (tok_.kind == Tok::end) fail(open, "unbalanced '(' in annotation");
      if (is("(")) ++depth;
      if (is(")")) --depth;
      take();
    }
  }

  // --- types ----------------------------------------------------------------

  TypeRef type_spec() {
    const Token start = tok_;
    if (tok_.kind != Tok::identifier && !is("::")) expected("a type");
    if (std::optional<Primitive> p = primitive()) return TypeRef::primitive(*p);
    if (accept("string")) {
      if (accept("<")) {
        const uint32_t bound = positive_u32("a string bound");
        expect(">", "after the string bound");
        return TypeRef::string(bound);
      }
      return TypeRef::string();
    }
    if (accept("sequence")) {
      expect("<", "after sequence");
      const Token elem_tok = tok_;
      const TypeRef element = type_spec();
      if (element.kind() == TypeRef::Kind::array) fail(elem_tok, "sequence of an array");
      uint32_t bound = 0;
      if (accept(",")) bound = positive_u32("a sequence bound");
      expect(">", "to close the sequence");
      return TypeRef::sequence(element, bound);
    }
    if (is("wstring") || is("wchar") || is("map") || is("fixed") || is("any")) {
      fail(start, tok_.text + " is not supported");
    }
    return type_name();
  }

  std::optional<Primitive> primitive() {
    static const std::map<std::string, Primitive, std::less<>> kSimple = {
        {"boolean", Primitive::boolean}, {"octet", Primitive::octet},
        {"char", Primitive::char8},      {"int8", Primitive::int8},
        {"uint8", Primitive::uint8},     {"int16", Primitive::int16},
        {"uint16", Primitive::uint16},   {"int32", Primitive::int32},
        {"uint32", Primitive::uint32},   {"int64", Primitive::int64},
        {"uint64", Primitive::uint64},   {"float", Primitive::float32},
        {"double", Primitive::float64},  {"short", Primitive::int16}};
    if (tok_.kind != Tok::identifier) return std::nullopt;
    if (const auto it = kSimple.find(tok_.text); it != kSimple.end()) {
      take();
      return it->second;
    }
    const Token start = tok_;
    if (accept("unsigned")) {
      if (accept("short")) return Primitive::uint16;
      if (accept("long")) return accept("long") ? Primitive::uint64 : Primitive::uint32;
      fail(start, "expected short or long after unsigned");
    }
    if (accept("long")) {
      if (accept("double")) fail(start, "long double is not supported");
      return accept("long") ? Primitive::int64 : Primitive::int32;
    }
    return std::nullopt;
  }

  // A scoped name that must be a defined (or forward-declared) type.
  TypeRef type_name() {
    const Token start = tok_;
    const auto [name, absolute] = scoped_name("a type name");
    const std::string found = lookup(name, absolute, [&](const std::string& candidate) {
      return lib_.find(candidate) != nullptr || forward_.count(candidate) != 0;
    });
    if (found.empty()) {
      if (lib_.find_constant(name) != nullptr) fail(start, name + " is a constant, not a type");
      fail(start, "unknown type '" + name + "' (types must be declared before use)");
    }
    return TypeRef::named(found);
  }

  std::pair<std::string, bool> scoped_name(const std::string& what) {
    const bool absolute = accept("::");
    std::string name = identifier(what);
    while (accept("::")) name += "::" + identifier(what);
    return {name, absolute};
  }

  // IDL name lookup: the innermost enclosing scope first.
  template <class Exists>
  std::string lookup(const std::string& name, bool absolute, Exists exists) const {
    if (absolute) return exists(name) ? name : std::string();
    for (size_t n = scope_.size() + 1; n-- > 0;) {
      std::string candidate;
      for (size_t i = 0; i < n; ++i) candidate += scope_[i] + "::";
      candidate += name;
      if (exists(candidate)) return candidate;
    }
    return {};
  }

  uint32_t positive_u32(const std::string& what) {
    const Token start = tok_;
    const Value v = expression();
    if (v.kind != Value::Kind::integer || v.i < 1 || v.i > 4294967295u) {
      fail(start, "expected " + what + " (a positive 32-bit integer)");
    }
    return static_cast<uint32_t>(v.i);
  }

  // --- constant expressions -------------------------------------------------

  Value expression() { return binary(0); }

  static int precedence(std::string_view op) {
    if (op == "|") return 1;
    if (op == "^") return 2;
    if (op == "&") return 3;
    if (op == "+" || op == "-") return 5;
    if (op == "*" || op == "/" || op == "%") return 6;
    return 0;
  }

  // No shifts: "sequence<sequence<T, 4>>" would be ambiguous.
  std::string peek_operator() {
    if (tok_.kind != Tok::punct) return {};
    if (tok_.text == "<" || tok_.text == ">") return {};
    return tok_.text;
  }

  Value binary(int min_precedence) {
    Value left = unary();
    for (;;) {
      std::string op = peek_operator();
      const int p = precedence(op);
      if (p == 0 || p <= min_precedence) return left;
      const Token op_tok = take();
      const Value right = binary(p);
      left = apply(op, left, right, op_tok);
    }
  }

  Value apply(const std::string& op, const Value& a, const Value& b, const Token& at) {
    const bool ints = a.kind == Value::Kind::integer && b.kind == Value::Kind::integer;
    const bool nums = (a.kind == Value::Kind::integer || a.kind == Value::Kind::floating) &&
                      (b.kind == Value::Kind::integer || b.kind == Value::Kind::floating);
    if (!nums) fail(at, "operator " + op + " needs numbers");
    Value r;
    if (ints) {
      r.kind = Value::Kind::integer;
      if ((op == "/" || op == "%") && b.i == 0) fail(at, "division by zero");
      if (op == "+") r.i = a.i + b.i;
      if (op == "-") r.i = a.i - b.i;
      if (op == "*") r.i = a.i * b.i;
      if (op == "/") r.i = a.i / b.i;
      if (op == "%") r.i = a.i % b.i;
      if (op == "&") r.i = a.i & b.i;
      if (op == "|") r.i = a.i | b.i;
      if (op == "^") r.i = a.i ^ b.i;
      return r;
    }
    if (op != "+" && op != "-" && op != "*" && op != "/") {
      fail(at, "operator " + op + " needs integers");
    }
    const double x = a.kind == Value::Kind::integer ? static_cast<double>(a.i) : a.d;
    const double y = b.kind == Value::Kind::integer ? static_cast<double>(b.i) : b.d;
    r.kind = Value::Kind::floating;
    r.d = op == "+" ? x + y : op == "-" ? x - y : op == "*" ? x * y : x / y;
    return r;
  }

  Value unary() {
    const Token start = tok_;
    if (accept("-") || accept("+") || accept("~")) {
      Value v = unary();
      if (start.text == "~") {
        if (v.kind != Value::Kind::integer) fail(start, "~ needs an integer");
        v.i = ~v.i;
      } else if (start.text == "-") {
        if (v.kind == Value::Kind::integer) {
          v.i = -v.i;
        } else if (v.kind == Value::Kind::floating) {
          v.d = -v.d;
        } else {
          fail(start, "- needs a number");
        }
      }
      return v;
    }
    return primary();
  }

  Value primary() {
    Value v;
    if (accept("(")) {
      v = expression();
      expect(")", "to close the parenthesis");
      return v;
    }
    switch (tok_.kind) {
      case Tok::integer:
        v.kind = Value::Kind::integer;
        v.i = static_cast<Int>(take().integer);
        return v;
      case Tok::floating:
        v.kind = Value::Kind::floating;
        v.d = take().floating;
        return v;
      case Tok::string:
        v.kind = Value::Kind::string;
        v.s = take().text;
        while (tok_.kind == Tok::string) v.s += take().text;  // "a" "b"
        return v;
      case Tok::character:
        v.kind = Value::Kind::integer;
        v.i = static_cast<unsigned char>(take().text[0]);
        return v;
      default:
        break;
    }
    if (accept("TRUE")) {
      v.kind = Value::Kind::boolean;
      v.b = true;
      return v;
    }
    if (accept("FALSE")) {
      v.kind = Value::Kind::boolean;
      return v;
    }
    if (tok_.kind == Tok::identifier || is("::")) {
      const Token start = tok_;
      const auto [name, absolute] = scoped_name("a constant name");
      const std::string found = lookup(name, absolute, [&](const std::string& candidate) {
        return lib_.find_constant(candidate) != nullptr;
      });
      if (found.empty()) fail(start, "unknown constant '" + name + "'");
      const ConstantValue& cv = lib_.find_constant(found)->value;
      if (const auto* b = std::get_if<bool>(&cv)) {
        v.kind = Value::Kind::boolean;
        v.b = *b;
      } else if (const auto* i = std::get_if<int64_t>(&cv)) {
        v.i = *i;
      } else if (const auto* u = std::get_if<uint64_t>(&cv)) {
        v.i = static_cast<Int>(*u);
      } else if (const auto* d = std::get_if<double>(&cv)) {
        v.kind = Value::Kind::floating;
        v.d = *d;
      } else {
        v.kind = Value::Kind::string;
        v.s = std::get<std::string>(cv);
      }
      return v;
    }
    expected("a value");
  }

  Lexer lexer_;
  ParseOptions options_;
  Token tok_;
  std::vector<std::string> scope_;
  TypeLibrary lib_;
  std::string last_struct_;
  std::set<std::string, std::less<>> forward_;
};

}  // namespace

TypeLibrary parse_idl(std::string_view text, const ParseOptions& options) {
  return Parser(text, options).run();
}

}  // namespace armstack::dyntype
