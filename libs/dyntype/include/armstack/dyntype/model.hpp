#pragma once
// A model of DDS topic types known only at run time: the subset of XTypes a
// recorder needs (structs, enums, typedefs, sequences, arrays, strings,
// primitives). Names are scoped without a leading "::" ("armstack::SampleStamp").
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace armstack::dyntype {

enum class Primitive : uint8_t {
  boolean,
  octet,
  int8,
  uint8,
  char8,
  int16,
  uint16,
  int32,
  uint32,
  int64,
  uint64,
  float32,
  float64,
};

// The IDL spelling: "boolean", "octet", "char", "int16", "float", "double", ...
std::string_view idl_name(Primitive p);
// Bytes on the wire (and the XCDR alignment before the XCDR2 cap of 4).
uint32_t wire_size(Primitive p);

// One use of a type: a primitive, a (bounded) string, a sequence, an array,
// or a reference by name to a struct, enum or typedef of the library.
class TypeRef {
 public:
  enum class Kind : uint8_t { primitive, string, sequence, array, named };

  TypeRef() = default;  // int32
  static TypeRef primitive(Primitive p);
  static TypeRef string(uint32_t bound = 0);  // bound 0: unbounded
  static TypeRef sequence(TypeRef element, uint32_t bound = 0);
  // T[a][b]: dims {a, b}, outermost first. An array of an (anonymous) array
  // becomes one array with the dims joined, as in XTypes.
  static TypeRef array(TypeRef element, std::vector<uint32_t> dims);
  static TypeRef named(std::string scoped_name);

  [[nodiscard]] Kind kind() const { return kind_; }
  [[nodiscard]] Primitive primitive_kind() const { return primitive_; }
  [[nodiscard]] uint32_t bound() const { return bound_; }
  [[nodiscard]] const std::vector<uint32_t>& dims() const { return dims_; }
  [[nodiscard]] const TypeRef& element() const;  // sequence and array only
  [[nodiscard]] const std::string& name() const { return name_; }
  // IDL-like text for messages: "sequence<double, 8>", "double[3][3]".
  [[nodiscard]] std::string to_string() const;

  bool operator==(const TypeRef&) const = default;

 private:
  Kind kind_ = Kind::primitive;
  Primitive primitive_ = Primitive::int32;
  uint32_t bound_ = 0;
  std::vector<uint32_t> dims_;
  std::vector<TypeRef> element_;  // zero or one: keeps TypeRef a plain value
  std::string name_;
};

enum class Extensibility : uint8_t { final_, appendable, mutable_ };
std::string_view to_string(Extensibility e);  // "final", "appendable", "mutable"

struct Member {
  std::string name;
  TypeRef type;
  bool key = false;
  bool operator==(const Member&) const = default;
};

// Base-struct members (struct B : A) are folded into the derived struct: the
// wire format is the same and Foxglove's IDL parser has no inheritance.
struct StructType {
  std::string name;
  Extensibility extensibility = Extensibility::final_;
  std::vector<Member> members;
  bool operator==(const StructType&) const = default;
};

struct Enumerator {
  std::string name;
  int32_t value = 0;
  bool operator==(const Enumerator&) const = default;
};

struct EnumType {
  std::string name;
  uint16_t bit_bound = 32;  // 1..8: one byte on the wire, 9..16: two, else four
  std::vector<Enumerator> enumerators;
  bool operator==(const EnumType&) const = default;
};

struct AliasType {
  std::string name;
  TypeRef type;
  bool operator==(const AliasType&) const = default;
};

using TypeDef = std::variant<StructType, EnumType, AliasType>;
const std::string& name_of(const TypeDef& def);
// Names a definition refers to directly (member, element and alias types).
std::vector<std::string> dependencies_of(const TypeDef& def);

// IDL `const` declarations (only from parsed IDL; TypeObjects carry none).
using ConstantValue = std::variant<bool, int64_t, uint64_t, double, std::string>;
struct Constant {
  std::string name;
  TypeRef type;  // a primitive or a string
  ConstantValue value;
  bool operator==(const Constant&) const = default;
};

// The named types of one topic (or one IDL file) and which struct is the
// topic type.
class TypeLibrary {
 public:
  std::string top_level;  // scoped name of the topic's struct

  // Adds a definition; throws Error when the name is taken.
  void add(TypeDef def);
  void add(Constant constant);

  [[nodiscard]] const TypeDef* find(std::string_view name) const;
  // Throws Error naming `name` when it is not defined.
  [[nodiscard]] const TypeDef& at(std::string_view name) const;
  [[nodiscard]] const Constant* find_constant(std::string_view name) const;
  // The top-level struct; throws Error when it is missing or not a struct.
  [[nodiscard]] const StructType& top() const;
  // Follows typedefs down to a primitive, string, sequence, array or a named
  // struct or enum. Throws Error on an unknown name or a typedef loop.
  [[nodiscard]] const TypeRef& resolve(const TypeRef& ref) const;

  [[nodiscard]] const std::map<std::string, TypeDef, std::less<>>& types() const { return types_; }
  [[nodiscard]] const std::map<std::string, Constant, std::less<>>& constants() const {
    return constants_;
  }
  // Type names in the order they were added.
  [[nodiscard]] const std::vector<std::string>& definition_order() const { return order_; }
  // Type names with every type after the types it uses, otherwise in
  // definition order, the top-level struct as late as possible. Throws Error
  // for recursive types (IDL would need forward declarations).
  [[nodiscard]] std::vector<std::string> dependency_order() const;

  // Throws Error for: a missing top-level struct, an unknown type name, an
  // empty struct or enum, duplicate member or enumerator names, a zero array
  // dimension, a struct that contains itself other than through a sequence.
  void validate() const;

  // Equal types, constants and top level; the definition order is not compared.
  bool operator==(const TypeLibrary& other) const;

 private:
  std::map<std::string, TypeDef, std::less<>> types_;
  std::map<std::string, Constant, std::less<>> constants_;
  std::vector<std::string> order_;
};

// Splits "a::b::C" into {"a", "b", "C"}.
std::vector<std::string> split_scoped(std::string_view name);

}  // namespace armstack::dyntype
