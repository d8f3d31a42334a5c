#include <charconv>
#include <cmath>
#include <cstdio>

#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"

namespace armstack::dyntype {

namespace {

// Type text for a use of a type where IDL allows only a type spec (a
// sequence element, a member's or typedef's type before its array dims).
std::string type_spec(const TypeRef& t, const std::string& where) {
  switch (t.kind()) {
    case TypeRef::Kind::primitive:
      return std::string(idl_name(t.primitive_kind()));
    case TypeRef::Kind::string:
      return t.bound() == 0 ? "string" : "string<" + std::to_string(t.bound()) + ">";
    case TypeRef::Kind::named:
      return t.name();
    case TypeRef::Kind::sequence:
      if (t.element().kind() == TypeRef::Kind::array) {
        throw Error(where + ": a sequence of an anonymous array (" + t.to_string() +
                    ") needs a typedef in IDL");
      }
      return "sequence<" + type_spec(t.element(), where) +
             (t.bound() == 0 ? "" : ", " + std::to_string(t.bound())) + ">";
    case TypeRef::Kind::array:
      break;
  }
  throw Error(where + ": unexpected array type " + t.to_string());
}

// "TYPE NAME[DIMS]".
std::string declaration(const TypeRef& t, const std::string& name, const std::string& where) {
  if (t.kind() != TypeRef::Kind::array) return type_spec(t, where) + " " + name;
  std::string s = type_spec(t.element(), where) + " " + name;
  for (uint32_t d : t.dims()) s += "[" + std::to_string(d) + "]";
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string constant_value(const Constant& c) {
  if (const auto* b = std::get_if<bool>(&c.value)) return *b ? "TRUE" : "FALSE";
  if (const auto* s = std::get_if<std::string>(&c.value)) return quote(*s);
  if (const auto* u = std::get_if<uint64_t>(&c.value)) return std::to_string(*u);
  if (const auto* i = std::get_if<int64_t>(&c.value)) {
    if (c.type.kind() == TypeRef::Kind::primitive && c.type.primitive_kind() == Primitive::char8) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "'\\x%02x'", static_cast<unsigned>(*i) & 0xffu);
      return buf;
    }
    return std::to_string(*i);
  }
  const double d = std::get<double>(c.value);
  if (!std::isfinite(d)) throw Error("constant " + c.name + " is not finite");
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, d);
  std::string s(buf, r.ptr);
  // Keeps it a floating literal, not an integer one.
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

class Writer {
 public:
  std::string finish() {
    enter({});
    return std::move(out_);
  }

  // Closes and opens modules so that `scope` is current.
  void enter(const std::vector<std::string>& scope) {
    size_t common = 0;
    while (common < scope.size() && common < scope_.size() && scope[common] == scope_[common]) {
      ++common;
    }
    while (scope_.size() > common) {
      scope_.pop_back();
      line("};");
    }
    while (scope_.size() < scope.size()) {
      line("module " + scope[scope_.size()] + " {");
      scope_.push_back(scope[scope_.size()]);
    }
  }

  void line(const std::string& text) {
    out_.append(2 * scope_.size(), ' ');
    out_ += text;
    out_ += '\n';
  }

 private:
  std::string out_;
  std::vector<std::string> scope_;
};

// Module path and local name of a scoped name.
std::pair<std::vector<std::string>, std::string> place(const std::string& scoped) {
  std::vector<std::string> parts = split_scoped(scoped);
  std::string local = parts.back();
  parts.pop_back();
  return {parts, local};
}

void write_def(Writer& w, const TypeDef& def) {
  const auto [scope, local] = place(name_of(def));
  w.enter(scope);
  if (const auto* s = std::get_if<StructType>(&def)) {
    w.line("@" + std::string(to_string(s->extensibility)) + " struct " + local + " {");
    for (const auto& m : s->members) {
      w.line(std::string("  ") + (m.key ? "@key " : "") +
             declaration(m.type, m.name, s->name + "." + m.name) + ";");
    }
    w.line("};");
  } else if (const auto* e = std::get_if<EnumType>(&def)) {
    w.line((e->bit_bound != 32 ? "@bit_bound(" + std::to_string(e->bit_bound) + ") " : "") +
           "enum " + local + " {");
    int64_t next = 0;
    for (size_t i = 0; i < e->enumerators.size(); ++i) {
      const Enumerator& en = e->enumerators[i];
      const std::string value =
          en.value != next ? "@value(" + std::to_string(en.value) + ") " : std::string();
      w.line("  " + value + en.name + (i + 1 < e->enumerators.size() ? "," : ""));
      next = int64_t{en.value} + 1;
    }
    w.line("};");
  } else {
    const auto& a = std::get<AliasType>(def);
    w.line("typedef " + declaration(a.type, local, "typedef " + a.name) + ";");
  }
}

}  // namespace

std::string to_idl(const TypeLibrary& library) {
  if (!library.top_level.empty()) library.validate();
  const std::vector<std::string> order = library.dependency_order();
  Writer w;
  for (const auto& [name, c] : library.constants()) {
    const auto [scope, local] = place(name);
    w.enter(scope);
    w.line("const " + type_spec(c.type, "const " + name) + " " + local + " = " + constant_value(c) +
           ";");
  }
  for (const auto& name : order) write_def(w, library.at(name));
  return w.finish();
}

}  // namespace armstack::dyntype
