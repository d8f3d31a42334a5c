#include "armstack/dyntype/model.hpp"

#include <set>

#include "armstack/dyntype/error.hpp"

namespace armstack::dyntype {

std::string_view idl_name(Primitive p) {
  switch (p) {
    case Primitive::boolean:
      return "boolean";
    case Primitive::octet:
      return "octet";
    case Primitive::int8:
      return "int8";
    case Primitive::uint8:
      return "uint8";
    case Primitive::char8:
      return "char";
    case Primitive::int16:
      return "int16";
    case Primitive::uint16:
      return "uint16";
    case Primitive::int32:
      return "int32";
    case Primitive::uint32:
      return "uint32";
    case Primitive::int64:
      return "int64";
    case Primitive::uint64:
      return "uint64";
    case Primitive::float32:
      return "float";
    case Primitive::float64:
      return "double";
  }
  return "?";
}

uint32_t wire_size(Primitive p) {
  switch (p) {
    case Primitive::boolean:
    case Primitive::octet:
    case Primitive::int8:
    case Primitive::uint8:
    case Primitive::char8:
      return 1;
    case Primitive::int16:
    case Primitive::uint16:
      return 2;
    case Primitive::int32:
    case Primitive::uint32:
    case Primitive::float32:
      return 4;
    case Primitive::int64:
    case Primitive::uint64:
    case Primitive::float64:
      return 8;
  }
  return 1;
}

TypeRef TypeRef::primitive(Primitive p) {
  TypeRef t;
  t.kind_ = Kind::primitive;
  t.primitive_ = p;
  return t;
}

TypeRef TypeRef::string(uint32_t bound) {
  TypeRef t;
  t.kind_ = Kind::string;
  t.bound_ = bound;
  return t;
}

TypeRef TypeRef::sequence(TypeRef element, uint32_t bound) {
  TypeRef t;
  t.kind_ = Kind::sequence;
  t.bound_ = bound;
  t.element_.push_back(std::move(element));
  return t;
}

TypeRef TypeRef::array(TypeRef element, std::vector<uint32_t> dims) {
  if (element.kind_ == Kind::array) {
    dims.insert(dims.end(), element.dims_.begin(), element.dims_.end());
    TypeRef inner = element.element_.front();
    return array(std::move(inner), std::move(dims));
  }
  TypeRef t;
  t.kind_ = Kind::array;
  t.dims_ = std::move(dims);
  t.element_.push_back(std::move(element));
  return t;
}

TypeRef TypeRef::named(std::string scoped_name) {
  TypeRef t;
  t.kind_ = Kind::named;
  t.name_ = std::move(scoped_name);
  return t;
}

const TypeRef& TypeRef::element() const {
  if (element_.empty()) throw Error("type " + to_string() + " has no element type");
  return element_.front();
}

std::string TypeRef::to_string() const {
  switch (kind_) {
    case Kind::primitive:
      return std::string(idl_name(primitive_));
    case Kind::string:
      return bound_ == 0 ? "string" : "string<" + std::to_string(bound_) + ">";
    case Kind::sequence:
      return "sequence<" + element_.front().to_string() +
             (bound_ == 0 ? "" : ", " + std::to_string(bound_)) + ">";
    case Kind::array: {
      std::string s = element_.front().to_string();
      for (uint32_t d : dims_) s += "[" + std::to_string(d) + "]";
      return s;
    }
    case Kind::named:
      return name_;
  }
  return "?";
}

std::string_view to_string(Extensibility e) {
  switch (e) {
    case Extensibility::final_:
      return "final";
    case Extensibility::appendable:
      return "appendable";
    case Extensibility::mutable_:
      return "mutable";
  }
  return "?";
}

const std::string& name_of(const TypeDef& def) {
  return std::visit([](const auto& d) -> const std::string& { return d.name; }, def);
}

namespace {

void collect_names(const TypeRef& ref, std::vector<std::string>& out) {
  switch (ref.kind()) {
    case TypeRef::Kind::named:
      out.push_back(ref.name());
      break;
    case TypeRef::Kind::sequence:
    case TypeRef::Kind::array:
      collect_names(ref.element(), out);
      break;
    default:
      break;
  }
}

}  // namespace

std::vector<std::string> dependencies_of(const TypeDef& def) {
  std::vector<std::string> out;
  if (const auto* s = std::get_if<StructType>(&def)) {
    for (const auto& m : s->members) collect_names(m.type, out);
  } else if (const auto* a = std::get_if<AliasType>(&def)) {
    collect_names(a->type, out);
  }
  return out;
}

std::vector<std::string> split_scoped(std::string_view name) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (;;) {
    const size_t sep = name.find("::", start);
    if (sep == std::string_view::npos) {
      parts.emplace_back(name.substr(start));
      return parts;
    }
    parts.emplace_back(name.substr(start, sep - start));
    start = sep + 2;
  }
}

void TypeLibrary::add(TypeDef def) {
  const std::string name = name_of(def);
  if (name.empty()) throw Error("type definition without a name");
  if (types_.count(name) != 0 || constants_.count(name) != 0) {
    throw Error("type " + name + " is defined twice");
  }
  types_.emplace(name, std::move(def));
  order_.push_back(name);
}

void TypeLibrary::add(Constant constant) {
  if (constant.name.empty()) throw Error("constant without a name");
  if (types_.count(constant.name) != 0 || constants_.count(constant.name) != 0) {
    throw Error("constant " + constant.name + " is defined twice");
  }
  std::string name = constant.name;
  constants_.emplace(std::move(name), std::move(constant));
}

const TypeDef* TypeLibrary::find(std::string_view name) const {
  const auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

const TypeDef& TypeLibrary::at(std::string_view name) const {
  const TypeDef* def = find(name);
  if (def == nullptr) throw Error("unknown type " + std::string(name));
  return *def;
}

const Constant* TypeLibrary::find_constant(std::string_view name) const {
  const auto it = constants_.find(name);
  return it == constants_.end() ? nullptr : &it->second;
}

const StructType& TypeLibrary::top() const {
  if (top_level.empty()) throw Error("the type library names no top-level type");
  const auto* s = std::get_if<StructType>(&at(top_level));
  if (s == nullptr) throw Error("top-level type " + top_level + " is not a struct");
  return *s;
}

const TypeRef& TypeLibrary::resolve(const TypeRef& ref) const {
  const TypeRef* current = &ref;
  for (size_t hops = 0; current->kind() == TypeRef::Kind::named; ++hops) {
    const auto* alias = std::get_if<AliasType>(&at(current->name()));
    if (alias == nullptr) return *current;
    if (hops > types_.size()) throw Error("typedef loop through " + ref.name());
    current = &alias->type;
  }
  return *current;
}

std::vector<std::string> TypeLibrary::dependency_order() const {
  enum class Mark { none, active, done };
  std::map<std::string, Mark, std::less<>> marks;
  std::vector<std::string> out;
  out.reserve(types_.size());
  // Depth-first, dependencies first; a name met again while active is a cycle.
  std::function<void(const std::string&, const std::string&)> visit = [&](const std::string& name,
                                                                          const std::string& from) {
    const TypeDef& def = at(name);
    Mark& mark = marks[name];
    if (mark == Mark::done) return;
    if (mark == Mark::active) {
      throw Error("recursive type " + name + " (used by " + from +
                  ") cannot be written as IDL without forward declarations");
    }
    mark = Mark::active;
    for (const auto& dep : dependencies_of(def)) visit(dep, name);
    marks[name] = Mark::done;
    out.push_back(name);
  };
  for (const auto& name : order_) {
    if (name != top_level) visit(name, name);
  }
  if (!top_level.empty() && find(top_level) != nullptr) visit(top_level, top_level);
  return out;
}

namespace {

void check_ref(const TypeLibrary& lib, const TypeRef& ref, const std::string& where) {
  switch (ref.kind()) {
    case TypeRef::Kind::named:
      if (lib.find(ref.name()) == nullptr) {
        throw Error(where + " uses unknown type " + ref.name());
      }
      break;
    case TypeRef::Kind::sequence:
      check_ref(lib, ref.element(), where);
      break;
    case TypeRef::Kind::array:
      if (ref.dims().empty()) throw Error(where + " is an array without dimensions");
      for (uint32_t d : ref.dims()) {
        if (d == 0) throw Error(where + " has an array dimension of 0");
      }
      check_ref(lib, ref.element(), where);
      break;
    default:
      break;
  }
}

// True when `ref` holds a `target` by value (not through a sequence).
bool contains_by_value(const TypeLibrary& lib, const TypeRef& ref, const std::string& target,
                       std::set<std::string>& seen) {
  const TypeRef& r = lib.resolve(ref);
  if (r.kind() == TypeRef::Kind::array) return contains_by_value(lib, r.element(), target, seen);
  if (r.kind() != TypeRef::Kind::named) return false;
  if (r.name() == target) return true;
  const auto* s = std::get_if<StructType>(&lib.at(r.name()));
  if (s == nullptr || !seen.insert(r.name()).second) return false;
  for (const auto& m : s->members) {
    if (contains_by_value(lib, m.type, target, seen)) return true;
  }
  return false;
}

}  // namespace

void TypeLibrary::validate() const {
  (void)top();
  for (const auto& [name, def] : types_) {
    if (const auto* s = std::get_if<StructType>(&def)) {
      if (s->members.empty()) throw Error("struct " + name + " has no members");
      std::set<std::string_view> names;
      for (const auto& m : s->members) {
        if (!names.insert(m.name).second) {
          throw Error("struct " + name + " has two members named " + m.name);
        }
        check_ref(*this, m.type, name + "." + m.name);
      }
      for (const auto& m : s->members) {
        std::set<std::string> seen;
        if (contains_by_value(*this, m.type, name, seen)) {
          throw Error("struct " + name + " contains itself through " + m.name +
                      " (only a sequence can hold its own type)");
        }
      }
    } else if (const auto* e = std::get_if<EnumType>(&def)) {
      if (e->enumerators.empty()) throw Error("enum " + name + " has no enumerators");
      if (e->bit_bound == 0 || e->bit_bound > 32) {
        throw Error("enum " + name + " has bit bound " + std::to_string(e->bit_bound));
      }
      std::set<std::string_view> names;
      for (const auto& en : e->enumerators) {
        if (!names.insert(en.name).second) {
          throw Error("enum " + name + " has two enumerators named " + en.name);
        }
      }
    } else if (const auto* a = std::get_if<AliasType>(&def)) {
      check_ref(*this, a->type, "typedef " + name);
      (void)resolve(TypeRef::named(name));
    }
  }
}

bool TypeLibrary::operator==(const TypeLibrary& other) const {
  return top_level == other.top_level && types_ == other.types_ && constants_ == other.constants_;
}

}  // namespace armstack::dyntype
