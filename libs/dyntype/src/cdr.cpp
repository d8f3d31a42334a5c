#include "armstack/dyntype/cdr.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>

#include "armstack/dyntype/error.hpp"

namespace armstack::dyntype {

std::optional<Encapsulation> plain_encapsulation(unsigned id) {
  switch (id) {
    case 0x0000:  // CDR_BE, CDR_LE (XCDR1)
    case 0x0001:
      return Encapsulation{false, (id & 1u) != 0};
    case 0x0006:  // CDR2_BE/LE, D_CDR2_BE/LE, and Cyclone's 0x10.. variants
    case 0x0007:
    case 0x0008:
    case 0x0009:
    case 0x0010:
    case 0x0011:
    case 0x0014:
    case 0x0015:
      return Encapsulation{true, (id & 1u) != 0};
    default:
      return std::nullopt;
  }
}

namespace {

constexpr int kMaxDepth = 100;
constexpr uint64_t kSizeCap = uint64_t{1} << 62;  // saturation for minimum sizes

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return std::min(kSizeCap, a + b);
}
uint64_t saturating_mul(uint64_t a, uint64_t b) {
  if (a != 0 && b > kSizeCap / a) return kSizeCap;
  return std::min(kSizeCap, a * b);
}

enum class NodeKind : uint8_t { primitive, string, enumeration, structure, sequence, array };

// The type resolved for coding: typedefs followed, names looked up once.
struct Node {
  NodeKind kind = NodeKind::primitive;
  Primitive primitive = Primitive::int32;
  uint32_t bound = 0;             // string, sequence (0 = unbounded)
  std::vector<uint32_t> dims;     // array
  uint64_t count = 1;             // array: product of dims
  const Node* element = nullptr;  // sequence, array
  const StructType* structure = nullptr;
  std::vector<const Node*> members;
  const EnumType* enumeration = nullptr;
  uint32_t enum_size = 4;
  uint64_t min_size = 0;   // fewest bytes a value can take (alignment aside)
  bool delimited = false;  // XCDR2 puts a DHEADER (byte count) before it
};

class Compiler {
 public:
  Compiler(const TypeLibrary& lib, std::deque<Node>& nodes) : lib_(lib), nodes_(nodes) {}

  const Node* build(const TypeRef& ref, const std::string& where) {
    const TypeRef& r = lib_.resolve(ref);
    switch (r.kind()) {
      case TypeRef::Kind::primitive: {
        Node& n = nodes_.emplace_back();
        n.kind = NodeKind::primitive;
        n.primitive = r.primitive_kind();
        n.min_size = wire_size(n.primitive);
        return &n;
      }
      case TypeRef::Kind::string: {
        Node& n = nodes_.emplace_back();
        n.kind = NodeKind::string;
        n.bound = r.bound();
        n.min_size = 5;  // length + NUL
        return &n;
      }
      case TypeRef::Kind::sequence: {
        ++sequences_;
        const Node* element = build(r.element(), where + "[]");
        --sequences_;
        Node& n = nodes_.emplace_back();
        n.kind = NodeKind::sequence;
        n.bound = r.bound();
        n.element = element;
        n.min_size = 4;
        n.delimited = element->kind != NodeKind::primitive;
        return &n;
      }
      case TypeRef::Kind::array: {
        const Node* element = build(r.element(), where + "[]");
        Node& n = nodes_.emplace_back();
        n.kind = NodeKind::array;
        n.dims = r.dims();
        n.element = element;
        for (uint32_t d : n.dims) n.count = saturating_mul(n.count, d);
        if (n.count > std::numeric_limits<uint32_t>::max()) {
          throw Error(where + ": array " + r.to_string() + " is too large");
        }
        n.min_size = saturating_mul(n.count, element->min_size);
        n.delimited = element->kind != NodeKind::primitive;
        return &n;
      }
      case TypeRef::Kind::named:
        break;
    }
    const TypeDef& def = lib_.at(r.name());
    if (const auto it = named_.find(r.name()); it != named_.end()) {
      if (const auto active = active_.find(r.name());
          active != active_.end() && sequences_ <= active->second) {
        throw Error(where + ": struct " + r.name() + " contains itself");
      }
      return it->second;
    }
    if (const auto* e = std::get_if<EnumType>(&def)) {
      Node& n = nodes_.emplace_back();
      n.kind = NodeKind::enumeration;
      n.enumeration = e;
      n.enum_size = e->bit_bound <= 8 ? 1 : e->bit_bound <= 16 ? 2 : 4;
      n.min_size = n.enum_size;
      named_.emplace(r.name(), &n);
      return &n;
    }
    const auto& s = std::get<StructType>(def);
    if (s.extensibility == Extensibility::mutable_) {
      throw Error(where + ": struct " + s.name +
                  " is @mutable; its parameter-list encoding is not supported");
    }
    // Registered before its members: a member reaching it again through a
    // sequence gets this node (finished by the time data is decoded).
    Node& n = nodes_.emplace_back();
    n.kind = NodeKind::structure;
    n.structure = &s;
    n.delimited = s.extensibility == Extensibility::appendable;
    named_.emplace(s.name, &n);
    active_.emplace(s.name, sequences_);
    for (const auto& m : s.members) {
      const Node* member = build(m.type, s.name + "." + m.name);
      n.members.push_back(member);
      n.min_size = saturating_add(n.min_size, member->min_size);
    }
    if (n.delimited) n.min_size = saturating_add(n.min_size, 4);
    active_.erase(s.name);
    return &n;
  }

 private:
  const TypeLibrary& lib_;
  std::deque<Node>& nodes_;
  std::map<std::string, const Node*, std::less<>> named_;
  std::map<std::string, size_t, std::less<>> active_;  // structs being built: sequences above
  size_t sequences_ = 0;
};

// --- text helpers ------------------------------------------------------------

// Length of the valid UTF-8 sequence at p (0: invalid).
size_t utf8_length(const unsigned char* p, size_t n) {
  const unsigned char c = p[0];
  if (c < 0x80) return 1;
  auto cont = [&](size_t i, unsigned char lo = 0x80, unsigned char hi = 0xBF) {
    return i < n && p[i] >= lo && p[i] <= hi;
  };
  if (c >= 0xC2 && c <= 0xDF) return cont(1) ? 2 : 0;
  if (c == 0xE0) return cont(1, 0xA0) && cont(2) ? 3 : 0;
  if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) return cont(1) && cont(2) ? 3 : 0;
  if (c == 0xED) return cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;
  if (c == 0xF0) return cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
  if (c >= 0xF1 && c <= 0xF3) return cont(1) && cont(2) && cont(3) ? 4 : 0;
  if (c == 0xF4) return cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;
  return 0;
}

std::string valid_utf8(std::string_view s) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const size_t n = utf8_length(p + i, s.size() - i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";  // U+FFFD
      ++i;
    } else {
      out.append(s.data() + i, n);
      i += n;
    }
  }
  return out;
}

template <class F>
std::string format_float(F v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// The double that prints like the float's shortest form (0.1f -> 0.1).
double float_for_json(float f) {
  if (!std::isfinite(f)) return static_cast<double>(f);
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0;
  std::from_chars(buf, r.ptr, d);
  return d;
}

uint64_t byteswap(uint64_t v, size_t size) {
  switch (size) {
    case 2:
      return __builtin_bswap16(static_cast<uint16_t>(v));
    case 4:
      return __builtin_bswap32(static_cast<uint32_t>(v));
    case 8:
      return __builtin_bswap64(v);
    default:
      return v;
  }
}

// --- decoding ----------------------------------------------------------------

template <class Visitor>
class Decoder {
 public:
  Decoder(std::span<const uint8_t> data, Visitor& visitor)
      : d_(data.data()), size_(data.size()), limit_(data.size()), v_(visitor) {}

  void run(const Node& root) {
    if (size_ < 4) {
      throw DecodeError(
          0, "",
          "a sample of " + std::to_string(size_) + " bytes has no 4-byte encapsulation header");
    }
    const unsigned id = (unsigned{d_[0]} << 8) | d_[1];
    if (const auto e = plain_encapsulation(id)) {
      v2_ = e->xcdr2;
      swap_ = e->little_endian != (std::endian::native == std::endian::little);
      pos_ = 4;
      value(root);
      return;
    }
    switch (id) {
      case 0x0002:
      case 0x0003:
      case 0x000a:
      case 0x000b:
      case 0x0012:
      case 0x0013:
        throw DecodeError(0, "", "parameter-list encoding (@mutable types) is not supported");
      default: {
        char buf[8];
        std::snprintf(buf, sizeof buf, "%04x", id);
        throw DecodeError(0, "", std::string("unknown encapsulation 0x") + buf);
      }
    }
  }

 private:
  [[noreturn]] void fail(size_t at, const std::string& message) const {
    throw DecodeError(at, path_, message);
  }

  void need(uint64_t n, const char* what) const {
    if (n > limit_ - pos_) {
      fail(pos_, "need " + std::to_string(n) + " bytes for " + what + ", " +
                     std::to_string(limit_ - pos_) + " left");
    }
  }

  void align(size_t size) {
    const size_t a = v2_ ? std::min<size_t>(size, 4) : size;
    const size_t pad = (a - (pos_ - 4) % a) % a;
    need(pad, "alignment padding");
    pos_ += pad;
  }

  uint64_t get(size_t size, const char* what) {
    align(size);
    need(size, what);
    uint64_t v = 0;
    if (std::endian::native == std::endian::little) {
      std::memcpy(&v, d_ + pos_, size);
    } else {
      std::memcpy(reinterpret_cast<uint8_t*>(&v) + (8 - size), d_ + pos_, size);
    }
    pos_ += size;
    return swap_ ? byteswap(v, size) : v;
  }

  void enter() {
    if (++depth_ > kMaxDepth) fail(pos_, "nested deeper than " + std::to_string(kMaxDepth));
  }

  // XCDR2 DHEADER: the byte count of what follows; limits reads to it.
  size_t open_delimited(const Node& n) {
    const size_t saved = limit_;
    if (v2_ && n.delimited) {
      const uint64_t size = get(4, "DHEADER");
      if (size > limit_ - pos_) {
        fail(pos_ - 4, "DHEADER of " + std::to_string(size) + " bytes exceeds the " +
                           std::to_string(limit_ - pos_) + " left");
      }
      limit_ = pos_ + size;
    }
    return saved;
  }
  void close_delimited(const Node& n, size_t saved) {
    if (v2_ && n.delimited) pos_ = limit_;  // skips members a newer writer appended
    limit_ = saved;
  }

  void value(const Node& n) {
    switch (n.kind) {
      case NodeKind::primitive:
        primitive(n.primitive);
        return;
      case NodeKind::string:
        string(n);
        return;
      case NodeKind::enumeration:
        enumeration(n);
        return;
      case NodeKind::structure:
        structure(n);
        return;
      case NodeKind::sequence:
        sequence(n);
        return;
      case NodeKind::array:
        array(n);
        return;
    }
  }

  void primitive(Primitive p) {
    const std::string_view name = idl_name(p);
    const char* what = name.data();  // idl_name() views literals: NUL-terminated
    const uint64_t raw = get(wire_size(p), what);
    switch (p) {
      case Primitive::boolean:
        if (raw > 1) fail(pos_ - 1, "boolean byte is " + std::to_string(raw) + ", not 0 or 1");
        v_.on_bool(path_, raw == 1);
        return;
      case Primitive::octet:
      case Primitive::uint8:
      case Primitive::uint16:
      case Primitive::uint32:
      case Primitive::uint64:
        v_.on_uint(path_, raw);
        return;
      case Primitive::int8:
      case Primitive::char8:
        v_.on_int(path_, static_cast<int8_t>(raw));
        return;
      case Primitive::int16:
        v_.on_int(path_, static_cast<int16_t>(raw));
        return;
      case Primitive::int32:
        v_.on_int(path_, static_cast<int32_t>(raw));
        return;
      case Primitive::int64:
        v_.on_int(path_, static_cast<int64_t>(raw));
        return;
      case Primitive::float32:
        v_.on_float(path_, std::bit_cast<float>(static_cast<uint32_t>(raw)));
        return;
      case Primitive::float64:
        v_.on_double(path_, std::bit_cast<double>(raw));
        return;
    }
  }

  void string(const Node& n) {
    const uint64_t length = get(4, "string length");
    const size_t at = pos_ - 4;
    if (length == 0) fail(at, "string length 0 (the length counts the terminating NUL)");
    if (length > limit_ - pos_) {
      fail(at, "string length " + std::to_string(length) + " exceeds the " +
                   std::to_string(limit_ - pos_) + " bytes left");
    }
    if (n.bound != 0 && length - 1 > n.bound) {
      fail(at, "string of " + std::to_string(length - 1) + " characters exceeds its bound " +
                   std::to_string(n.bound));
    }
    if (d_[pos_ + length - 1] != 0) fail(pos_ + length - 1, "string is not NUL-terminated");
    // IDL strings hold no NUL; a C reader would silently see a shorter one.
    if (const void* nul = std::memchr(d_ + pos_, 0, length - 1); nul != nullptr) {
      fail(static_cast<size_t>(static_cast<const uint8_t*>(nul) - d_), "string contains a NUL");
    }
    v_.on_string(path_, std::string_view(reinterpret_cast<const char*>(d_ + pos_), length - 1));
    pos_ += length;
  }

  void enumeration(const Node& n) {
    const uint64_t raw = get(n.enum_size, "enum");
    const int32_t value = n.enum_size == 4 ? static_cast<int32_t>(static_cast<uint32_t>(raw))
                                           : static_cast<int32_t>(raw);
    for (const auto& e : n.enumeration->enumerators) {
      if (e.value == value) {
        v_.on_enum(path_, e.name);
        return;
      }
    }
    fail(pos_ - n.enum_size,
         "value " + std::to_string(value) + " is not an enumerator of " + n.enumeration->name);
  }

  void structure(const Node& n) {
    enter();
    const size_t saved = open_delimited(n);
    v_.begin_struct();
    for (size_t i = 0; i < n.members.size(); ++i) {
      const std::string& name = n.structure->members[i].name;
      const size_t mark = path_.size();
      if (!path_.empty()) path_ += '.';
      path_ += name;
      v_.member(name);
      value(*n.members[i]);
      path_.resize(mark);
    }
    v_.end_struct();
    close_delimited(n, saved);
    --depth_;
  }

  // Checks `count` elements can fit before anything is built for them.
  void check_count(uint64_t count, const Node& element, size_t at, const char* what) const {
    const uint64_t min = std::max<uint64_t>(element.min_size, 1);
    if (count > (limit_ - pos_) / min) {
      fail(at, std::string(what) + " of " + std::to_string(count) + " elements needs at least " +
                   std::to_string(saturating_mul(count, min)) + " bytes, " +
                   std::to_string(limit_ - pos_) + " left");
    }
  }

  void elements(const Node& element, size_t count) {
    v_.begin_list(count);
    for (size_t i = 0; i < count; ++i) {
      const size_t mark = path_.size();
      path_ += '[';
      path_ += std::to_string(i);
      path_ += ']';
      value(element);
      path_.resize(mark);
    }
    v_.end_list();
  }

  void sequence(const Node& n) {
    enter();
    const size_t saved = open_delimited(n);
    const uint64_t count = get(4, "sequence length");
    const size_t at = pos_ - 4;
    if (n.bound != 0 && count > n.bound) {
      fail(at, "sequence length " + std::to_string(count) + " exceeds its bound " +
                   std::to_string(n.bound));
    }
    check_count(count, *n.element, at, "a sequence");
    elements(*n.element, count);
    close_delimited(n, saved);
    --depth_;
  }

  void array(const Node& n) {
    enter();
    const size_t saved = open_delimited(n);
    check_count(n.count, *n.element, pos_, "an array");
    dimension(n, 0);
    close_delimited(n, saved);
    --depth_;
  }

  void dimension(const Node& n, size_t d) {
    if (d + 1 == n.dims.size()) {
      elements(*n.element, n.dims[d]);
      return;
    }
    v_.begin_list(n.dims[d]);
    for (size_t i = 0; i < n.dims[d]; ++i) {
      const size_t mark = path_.size();
      path_ += '[';
      path_ += std::to_string(i);
      path_ += ']';
      dimension(n, d + 1);
      path_.resize(mark);
    }
    v_.end_list();
  }

  const uint8_t* d_;
  size_t size_;
  size_t limit_;
  Visitor& v_;
  size_t pos_ = 0;
  bool swap_ = false;
  bool v2_ = false;
  int depth_ = 0;
  std::string path_;
};

using ojson = nlohmann::ordered_json;

// Builds the JSON document. Parents are not touched while a child is open,
// so the pointers on the stack stay valid.
class JsonVisitor {
 public:
  ojson root;

  void begin_struct() { open(ojson::object()); }
  void member(std::string_view name) { key_ = name; }
  void end_struct() { stack_.pop_back(); }
  void begin_list(size_t n) {
    ojson& list = open(ojson::array());
    list.get_ref<ojson::array_t&>().reserve(n);
  }
  void end_list() { stack_.pop_back(); }

  void on_bool(const std::string&, bool v) { slot() = v; }
  void on_int(const std::string&, int64_t v) { slot() = v; }
  void on_uint(const std::string&, uint64_t v) { slot() = v; }
  void on_float(const std::string&, float v) { slot() = float_for_json(v); }
  void on_double(const std::string&, double v) { slot() = v; }
  void on_string(const std::string&, std::string_view v) { slot() = valid_utf8(v); }
  void on_enum(const std::string&, const std::string& name) { slot() = name; }

 private:
  ojson& slot() {
    if (stack_.empty()) return root;
    ojson& top = *stack_.back();
    if (top.is_object()) return top[std::string(key_)];
    top.push_back(nullptr);
    return top.back();
  }
  ojson& open(ojson value) {
    ojson& s = slot();
    s = std::move(value);
    stack_.push_back(&s);
    return s;
  }

  std::vector<ojson*> stack_;
  std::string_view key_;
};

class RowVisitor {
 public:
  FlatRow row;

  void begin_struct() {}
  void member(std::string_view) {}
  void end_struct() {}
  void begin_list(size_t) {}
  void end_list() {}

  void on_bool(const std::string& path, bool v) { add(path, v ? "true" : "false"); }
  void on_int(const std::string& path, int64_t v) { add(path, std::to_string(v)); }
  void on_uint(const std::string& path, uint64_t v) { add(path, std::to_string(v)); }
  void on_float(const std::string& path, float v) { add(path, format_float(v)); }
  void on_double(const std::string& path, double v) { add(path, format_float(v)); }
  void on_string(const std::string& path, std::string_view v) { add(path, valid_utf8(v)); }
  void on_enum(const std::string& path, const std::string& name) { add(path, name); }

 private:
  void add(const std::string& path, std::string value) {
    row.columns.push_back(path);
    row.values.push_back(std::move(value));
  }
};

// --- encoding ----------------------------------------------------------------

template <class Json>
class Encoder {
 public:
  explicit Encoder(const EncodeOptions& options)
      : v2_(options.version == XcdrVersion::xcdr2), big_(options.big_endian) {}

  std::vector<uint8_t> run(const Node& root, const Json& j) {
    const bool delimited = v2_ && root.delimited;
    const uint8_t id = v2_ ? (delimited ? 0x08 : 0x06) : 0x00;
    out_ = {0x00, static_cast<uint8_t>(id | (big_ ? 0 : 1)), 0x00, 0x00};
    value(root, j);
    const size_t pad = (4 - out_.size() % 4) % 4;
    out_.insert(out_.end(), pad, 0);
    out_[3] = static_cast<uint8_t>(pad);
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw Error((path_.empty() ? std::string("sample") : path_) + ": " + message);
  }

  void align(size_t size) {
    const size_t a = v2_ ? std::min<size_t>(size, 4) : size;
    while ((out_.size() - 4) % a != 0) out_.push_back(0);
  }

  void put(uint64_t v, size_t size) {
    align(size);
    for (size_t i = 0; i < size; ++i) {
      const size_t shift = 8 * (big_ ? size - 1 - i : i);
      out_.push_back(static_cast<uint8_t>(v >> shift));
    }
  }

  void put_at(size_t offset, uint32_t v) {
    for (size_t i = 0; i < 4; ++i) {
      const size_t shift = 8 * (big_ ? 3 - i : i);
      out_[offset + i] = static_cast<uint8_t>(v >> shift);
    }
  }

  // Reserves an XCDR2 DHEADER; returns where its count starts (0: none).
  size_t open_delimited(const Node& n) {
    if (!(v2_ && n.delimited)) return 0;
    put(0, 4);
    return out_.size();
  }
  void close_delimited(size_t start) {
    if (start != 0) put_at(start - 4, static_cast<uint32_t>(out_.size() - start));
  }

  void value(const Node& n, const Json& j) {
    switch (n.kind) {
      case NodeKind::primitive:
        primitive(n.primitive, j);
        return;
      case NodeKind::string:
        string(n, j);
        return;
      case NodeKind::enumeration:
        enumeration(n, j);
        return;
      case NodeKind::structure:
        structure(n, j);
        return;
      case NodeKind::sequence:
        sequence(n, j);
        return;
      case NodeKind::array:
        array(n, j);
        return;
    }
  }

  std::string got(const Json& j) const { return std::string(", got ") + j.type_name(); }

  void primitive(Primitive p, const Json& j) {
    const uint32_t size = wire_size(p);
    switch (p) {
      case Primitive::boolean:
        if (!j.is_boolean()) fail("expected a boolean" + got(j));
        put(j.template get<bool>() ? 1 : 0, 1);
        return;
      case Primitive::float32:
      case Primitive::float64: {
        double d = std::numeric_limits<double>::quiet_NaN();
        if (j.is_number()) {
          d = j.template get<double>();
        } else if (!j.is_null()) {
          fail("expected a number" + got(j));
        }
        if (p == Primitive::float32) {
          put(std::bit_cast<uint32_t>(static_cast<float>(d)), 4);
        } else {
          put(std::bit_cast<uint64_t>(d), 8);
        }
        return;
      }
      default:
        break;
    }
    // Integers: checked against the type's range.
    const bool is_signed = p == Primitive::int8 || p == Primitive::char8 || p == Primitive::int16 ||
                           p == Primitive::int32 || p == Primitive::int64;
    const unsigned bits = 8 * size;
    __extension__ typedef __int128 Int;
    Int v = 0;
    if (p == Primitive::char8 && j.is_string()) {
      const auto& s = j.template get_ref<const typename Json::string_t&>();
      if (s.size() != 1) fail("expected a one-character string for char");
      v = static_cast<unsigned char>(s[0]);
    } else if (j.is_number_unsigned()) {
      v = j.template get<uint64_t>();
    } else if (j.is_number_integer()) {
      v = j.template get<int64_t>();
    } else {
      fail("expected an integer" + got(j));
    }
    const Int lo = is_signed ? -(Int{1} << (bits - 1)) : 0;
    // char is a byte either way: -128..255.
    const Int hi =
        (is_signed && p != Primitive::char8) ? (Int{1} << (bits - 1)) - 1 : (Int{1} << bits) - 1;
    if (v < lo || v > hi) {
      fail("value " + std::string(j.dump()) + " is out of range for " + std::string(idl_name(p)));
    }
    put(static_cast<uint64_t>(v), size);
  }

  void string(const Node& n, const Json& j) {
    if (!j.is_string()) fail("expected a string" + got(j));
    const auto& s = j.template get_ref<const typename Json::string_t&>();
    if (s.find('\0') != std::string::npos) fail("string contains a NUL character");
    if (n.bound != 0 && s.size() > n.bound) {
      fail("string of " + std::to_string(s.size()) + " bytes exceeds its bound " +
           std::to_string(n.bound));
    }
    if (s.size() >= std::numeric_limits<uint32_t>::max()) fail("string too long");
    put(s.size() + 1, 4);
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }

  void enumeration(const Node& n, const Json& j) {
    const EnumType& e = *n.enumeration;
    const Enumerator* found = nullptr;
    if (j.is_string()) {
      const auto& s = j.template get_ref<const typename Json::string_t&>();
      for (const auto& en : e.enumerators) {
        if (en.name == s) found = &en;
      }
      if (found == nullptr) fail("'" + s + "' is not an enumerator of " + e.name);
    } else if (j.is_number_integer()) {
      const int64_t v = j.template get<int64_t>();
      for (const auto& en : e.enumerators) {
        if (en.value == v) found = &en;
      }
      if (found == nullptr) fail(std::to_string(v) + " is not a value of " + e.name);
    } else {
      fail("expected an enumerator name of " + e.name + got(j));
    }
    put(static_cast<uint32_t>(found->value), n.enum_size);
  }

  void structure(const Node& n, const Json& j) {
    if (!j.is_object()) fail("expected an object for " + n.structure->name + got(j));
    const size_t start = open_delimited(n);
    for (size_t i = 0; i < n.members.size(); ++i) {
      const std::string& name = n.structure->members[i].name;
      const size_t mark = path_.size();
      if (!path_.empty()) path_ += '.';
      path_ += name;
      const auto it = j.find(name);
      if (it == j.end()) fail("missing");
      value(*n.members[i], *it);
      path_.resize(mark);
    }
    if (j.size() != n.members.size()) {
      for (const auto& item : j.items()) {
        bool known = false;
        for (const auto& m : n.structure->members) known = known || m.name == item.key();
        if (!known) fail("unknown member '" + item.key() + "' of " + n.structure->name);
      }
    }
    close_delimited(start);
  }

  void elements(const Node& element, const Json& j) {
    for (size_t i = 0; i < j.size(); ++i) {
      const size_t mark = path_.size();
      path_ += "[" + std::to_string(i) + "]";
      value(element, j[i]);
      path_.resize(mark);
    }
  }

  void sequence(const Node& n, const Json& j) {
    if (!j.is_array()) fail("expected an array" + got(j));
    if (n.bound != 0 && j.size() > n.bound) {
      fail(std::to_string(j.size()) + " elements exceed the bound " + std::to_string(n.bound));
    }
    const size_t start = open_delimited(n);
    put(j.size(), 4);
    elements(*n.element, j);
    close_delimited(start);
  }

  void array(const Node& n, const Json& j) {
    const size_t start = open_delimited(n);
    dimension(n, 0, j);
    close_delimited(start);
  }

  void dimension(const Node& n, size_t d, const Json& j) {
    if (!j.is_array() || j.size() != n.dims[d]) {
      fail("expected an array of " + std::to_string(n.dims[d]) + got(j) +
           (j.is_array() ? " of " + std::to_string(j.size()) : ""));
    }
    if (d + 1 == n.dims.size()) {
      elements(*n.element, j);
      return;
    }
    for (size_t i = 0; i < j.size(); ++i) {
      const size_t mark = path_.size();
      path_ += "[" + std::to_string(i) + "]";
      dimension(n, d + 1, j[i]);
      path_.resize(mark);
    }
  }

  bool v2_;
  bool big_;
  std::vector<uint8_t> out_;
  std::string path_;
};

}  // namespace

struct Codec::Impl {
  TypeLibrary library;
  std::deque<Node> nodes;
  const Node* root = nullptr;
};

Codec::Codec(TypeLibrary library) {
  auto impl = std::make_shared<Impl>();
  impl->library = std::move(library);
  impl->library.validate();
  Compiler compiler(impl->library, impl->nodes);
  impl->root = compiler.build(TypeRef::named(impl->library.top_level), impl->library.top_level);
  impl_ = std::move(impl);
}

const TypeLibrary& Codec::library() const {
  return impl_->library;
}

nlohmann::ordered_json Codec::to_json(std::span<const uint8_t> sample) const {
  JsonVisitor visitor;
  Decoder<JsonVisitor>(sample, visitor).run(*impl_->root);
  return std::move(visitor.root);
}

FlatRow Codec::to_row(std::span<const uint8_t> sample) const {
  RowVisitor visitor;
  Decoder<RowVisitor>(sample, visitor).run(*impl_->root);
  return std::move(visitor.row);
}

std::vector<uint8_t> Codec::encode(const nlohmann::ordered_json& value,
                                   const EncodeOptions& options) const {
  return Encoder<nlohmann::ordered_json>(options).run(*impl_->root, value);
}

std::vector<uint8_t> Codec::encode(const nlohmann::json& value,
                                   const EncodeOptions& options) const {
  return Encoder<nlohmann::json>(options).run(*impl_->root, value);
}

}  // namespace armstack::dyntype
