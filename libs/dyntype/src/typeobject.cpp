#include "armstack/dyntype/typeobject.hpp"

#include <array>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "armstack/dyntype/error.hpp"

namespace armstack::dyntype {

// struct ddsi_typeinfo { DDS_XTypes_TypeInformation x; } and likewise for
// ddsi_typeid / ddsi_typeobj (dds/ddsi/ddsi_xt_impl.h): the wrapper and its
// only member share their address.
const DDS_XTypes_TypeInformation& xtypes_view(const dds_typeinfo_t* info) {
  return *reinterpret_cast<const DDS_XTypes_TypeInformation*>(info);
}

const dds_typeid_t* as_dds_typeid(const DDS_XTypes_TypeIdentifier& id) {
  return reinterpret_cast<const dds_typeid_t*>(&id);
}

namespace {

using Hash = std::array<uint8_t, 14>;

Hash hash_of(const DDS_XTypes_TypeIdentifier& id) {
  Hash h{};
  for (size_t i = 0; i < h.size(); ++i) h[i] = id._u.equivalence_hash[i];
  return h;
}

std::string hex(const Hash& h) {
  std::string s;
  char buf[3];
  for (uint8_t b : h) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

const char* kind_name(uint8_t kind) {
  switch (kind) {
    case DDS_XTypes_TK_ALIAS:
      return "alias";
    case DDS_XTypes_TK_ENUM:
      return "enum";
    case DDS_XTypes_TK_BITMASK:
      return "bitmask";
    case DDS_XTypes_TK_ANNOTATION:
      return "annotation";
    case DDS_XTypes_TK_STRUCTURE:
      return "struct";
    case DDS_XTypes_TK_UNION:
      return "union";
    case DDS_XTypes_TK_BITSET:
      return "bitset";
    case DDS_XTypes_TK_SEQUENCE:
      return "sequence";
    case DDS_XTypes_TK_ARRAY:
      return "array";
    case DDS_XTypes_TK_MAP:
      return "map";
    case DDS_XTypes_TK_STRING16:
      return "wstring";
    case DDS_XTypes_TK_CHAR16:
      return "wchar";
    case DDS_XTypes_TK_FLOAT128:
      return "long double";
    default:
      return "unknown kind";
  }
}

// XTypes 1.3 adds TK_INT8/TK_UINT8; Cyclone 0.10.2 reports int8 as TK_CHAR8
// and uint8 as TK_BYTE, other implementations may use the new codes.
constexpr uint8_t kTkInt8 = 0x0C;
constexpr uint8_t kTkUint8 = 0x0D;

class Converter {
 public:
  explicit Converter(const TypeObjectLookup& lookup) : lookup_(lookup) {}

  TypeLibrary run(const DDS_XTypes_TypeIdentifier& top) {
    if (top._d != DDS_XTypes_EK_COMPLETE) {
      throw Error("the top-level type identifier is " + describe(top) +
                  ", not a complete hashed one (a minimal type has no names)");
    }
    const TypeRef ref = hashed(top, "the top-level type");
    const TypeDef* def = ref.kind() == TypeRef::Kind::named ? lib_.find(ref.name()) : nullptr;
    if (def == nullptr || !std::holds_alternative<StructType>(*def)) {
      throw Error("the top-level type " + ref.to_string() + " is not a struct");
    }
    lib_.top_level = ref.name();
    lib_.validate();
    return std::move(lib_);
  }

 private:
  TypeRef ref(const DDS_XTypes_TypeIdentifier& id, const std::string& where) {
    switch (id._d) {
      case DDS_XTypes_TK_BOOLEAN:
        return TypeRef::primitive(Primitive::boolean);
      case DDS_XTypes_TK_BYTE:
        return TypeRef::primitive(Primitive::octet);
      case kTkInt8:
        return TypeRef::primitive(Primitive::int8);
      case kTkUint8:
        return TypeRef::primitive(Primitive::uint8);
      case DDS_XTypes_TK_CHAR8:
        return TypeRef::primitive(Primitive::char8);
      case DDS_XTypes_TK_INT16:
        return TypeRef::primitive(Primitive::int16);
      case DDS_XTypes_TK_UINT16:
        return TypeRef::primitive(Primitive::uint16);
      case DDS_XTypes_TK_INT32:
        return TypeRef::primitive(Primitive::int32);
      case DDS_XTypes_TK_UINT32:
        return TypeRef::primitive(Primitive::uint32);
      case DDS_XTypes_TK_INT64:
        return TypeRef::primitive(Primitive::int64);
      case DDS_XTypes_TK_UINT64:
        return TypeRef::primitive(Primitive::uint64);
      case DDS_XTypes_TK_FLOAT32:
        return TypeRef::primitive(Primitive::float32);
      case DDS_XTypes_TK_FLOAT64:
        return TypeRef::primitive(Primitive::float64);
      case DDS_XTypes_TI_STRING8_SMALL:
        return TypeRef::string(id._u.string_sdefn.bound);
      case DDS_XTypes_TI_STRING8_LARGE:
        return TypeRef::string(id._u.string_ldefn.bound);
      case DDS_XTypes_TI_PLAIN_SEQUENCE_SMALL:
        return TypeRef::sequence(element(id._u.seq_sdefn.element_identifier, where),
                                 id._u.seq_sdefn.bound);
      case DDS_XTypes_TI_PLAIN_SEQUENCE_LARGE:
        return TypeRef::sequence(element(id._u.seq_ldefn.element_identifier, where),
                                 id._u.seq_ldefn.bound);
      case DDS_XTypes_TI_PLAIN_ARRAY_SMALL: {
        const auto& b = id._u.array_sdefn.array_bound_seq;
        std::vector<uint32_t> dims(b._buffer, b._buffer + b._length);
        return TypeRef::array(element(id._u.array_sdefn.element_identifier, where),
                              std::move(dims));
      }
      case DDS_XTypes_TI_PLAIN_ARRAY_LARGE: {
        const auto& b = id._u.array_ldefn.array_bound_seq;
        std::vector<uint32_t> dims(b._buffer, b._buffer + b._length);
        return TypeRef::array(element(id._u.array_ldefn.element_identifier, where),
                              std::move(dims));
      }
      case DDS_XTypes_EK_COMPLETE:
        return hashed(id, where);
      case DDS_XTypes_EK_MINIMAL:
        throw Error(where + ": minimal type identifier " + describe(id) +
                    " (complete type information is needed for names)");
      case DDS_XTypes_TI_STRING16_SMALL:
      case DDS_XTypes_TI_STRING16_LARGE:
        throw Error(where + ": wstring is not supported");
      case DDS_XTypes_TI_PLAIN_MAP_SMALL:
      case DDS_XTypes_TI_PLAIN_MAP_LARGE:
        throw Error(where + ": map is not supported");
      case DDS_XTypes_TI_STRONGLY_CONNECTED_COMPONENT:
        throw Error(where + ": strongly connected (mutually recursive) types are not supported");
      default:
        throw Error(where + ": " + kind_name(id._d) + " (type identifier kind " +
                    std::to_string(id._d) + ") is not supported");
    }
  }

  TypeRef element(const DDS_XTypes_TypeIdentifier* id, const std::string& where) {
    if (id == nullptr) throw Error(where + ": collection without an element type");
    return ref(*id, where);
  }

  // A type referenced by hash: struct, enum and alias become named library
  // entries; a complete sequence or array object is an anonymous use.
  TypeRef hashed(const DDS_XTypes_TypeIdentifier& id, const std::string& where) {
    const Hash h = hash_of(id);
    if (const auto it = known_.find(h); it != known_.end()) return it->second;
    const DDS_XTypes_TypeObject* obj = lookup_(id);
    if (obj == nullptr) throw Error(where + ": no type object for " + describe(id));
    if (obj->_d != DDS_XTypes_EK_COMPLETE) {
      throw Error(where + ": type object for " + describe(id) + " is not a complete one");
    }
    const DDS_XTypes_CompleteTypeObject& c = obj->_u.complete;
    switch (c._d) {
      case DDS_XTypes_TK_STRUCTURE:
        return structure(h, c._u.struct_type);
      case DDS_XTypes_TK_ENUM:
        return enumeration(h, c._u.enumerated_type);
      case DDS_XTypes_TK_ALIAS:
        return alias(h, c._u.alias_type);
      case DDS_XTypes_TK_SEQUENCE: {
        const auto& s = c._u.sequence_type;
        TypeRef t = TypeRef::sequence(ref(s.element.common.type, where), s.header.common.bound);
        known_.emplace(h, t);
        return t;
      }
      case DDS_XTypes_TK_ARRAY: {
        const auto& a = c._u.array_type;
        const auto& b = a.header.common.bound_seq;
        TypeRef t = TypeRef::array(ref(a.element.common.type, where),
                                   std::vector<uint32_t>(b._buffer, b._buffer + b._length));
        known_.emplace(h, t);
        return t;
      }
      case DDS_XTypes_TK_UNION:
        throw Error(where + ": union " + c._u.union_type.header.detail.type_name +
                    " is not supported");
      case DDS_XTypes_TK_BITMASK:
        throw Error(where + ": bitmask " + c._u.bitmask_type.header.detail.type_name +
                    " is not supported");
      case DDS_XTypes_TK_BITSET:
        throw Error(where + ": bitset " + c._u.bitset_type.header.detail.type_name +
                    " is not supported");
      default:
        throw Error(where + ": " + kind_name(c._d) + " type objects are not supported");
    }
  }

  TypeRef structure(const Hash& h, const DDS_XTypes_CompleteStructType& st) {
    StructType s;
    s.name = st.header.detail.type_name;
    // Known before the members, so a member that refers back (through a
    // sequence) gets the name instead of looping.
    known_.emplace(h, TypeRef::named(s.name));
    if ((st.struct_flags & DDS_XTypes_IS_MUTABLE) != 0) {
      s.extensibility = Extensibility::mutable_;
    } else if ((st.struct_flags & DDS_XTypes_IS_APPENDABLE) != 0) {
      s.extensibility = Extensibility::appendable;
    }
    if (st.header.base_type._d != DDS_XTypes_TK_NONE) {
      const TypeRef base = ref(st.header.base_type, s.name + " (base type)");
      const auto* b = base.kind() == TypeRef::Kind::named
                          ? std::get_if<StructType>(lib_.find(base.name()))
                          : nullptr;
      if (b == nullptr) throw Error(s.name + ": base type " + base.to_string() + " is no struct");
      s.members = b->members;
    }
    for (uint32_t i = 0; i < st.member_seq._length; ++i) {
      const DDS_XTypes_CompleteStructMember& m = st.member_seq._buffer[i];
      const std::string where = s.name + "." + m.detail.name;
      if ((m.common.member_flags & DDS_XTypes_IS_OPTIONAL) != 0) {
        throw Error(where + ": @optional members are not supported");
      }
      s.members.push_back(Member{m.detail.name, ref(m.common.member_type_id, where),
                                 (m.common.member_flags & DDS_XTypes_IS_KEY) != 0});
    }
    std::string name = s.name;
    lib_.add(std::move(s));
    return TypeRef::named(std::move(name));
  }

  TypeRef enumeration(const Hash& h, const DDS_XTypes_CompleteEnumeratedType& et) {
    EnumType e;
    e.name = et.header.detail.type_name;
    e.bit_bound = et.header.common.bit_bound;
    for (uint32_t i = 0; i < et.literal_seq._length; ++i) {
      const auto& l = et.literal_seq._buffer[i];
      e.enumerators.push_back(Enumerator{l.detail.name, l.common.value});
    }
    TypeRef t = TypeRef::named(e.name);
    known_.emplace(h, t);
    lib_.add(std::move(e));
    return t;
  }

  TypeRef alias(const Hash& h, const DDS_XTypes_CompleteAliasType& at) {
    AliasType a;
    a.name = at.header.detail.type_name;
    TypeRef t = TypeRef::named(a.name);
    known_.emplace(h, t);
    a.type = ref(at.body.common.related_type, "typedef " + a.name);
    lib_.add(std::move(a));
    return t;
  }

  const TypeObjectLookup& lookup_;
  TypeLibrary lib_;
  std::map<Hash, TypeRef> known_;
};

struct TypeObjFree {
  void operator()(dds_typeobj_t* obj) const { (void)dds_free_typeobj(obj); }
};

struct TypeInfoFree {
  void operator()(dds_typeinfo_t* info) const { (void)dds_free_typeinfo(info); }
};

}  // namespace

std::string describe(const DDS_XTypes_TypeIdentifier& id) {
  if (id._d == DDS_XTypes_EK_COMPLETE) return "complete " + hex(hash_of(id));
  if (id._d == DDS_XTypes_EK_MINIMAL) return "minimal " + hex(hash_of(id));
  if (id._d == DDS_XTypes_TK_NONE) return "none";
  return std::string(kind_name(id._d)) + " (" + std::to_string(id._d) + ")";
}

TypeLibrary library_from_type_objects(const DDS_XTypes_TypeIdentifier& top,
                                      const TypeObjectLookup& lookup) {
  return Converter(lookup).run(top);
}

TypeLibrary library_from_typeinfo(dds_entity_t entity, const dds_typeinfo_t* info,
                                  std::chrono::nanoseconds timeout) {
  if (info == nullptr) {
    throw Error("no type information (the remote side does not send XTypes type information)");
  }
  const DDS_XTypes_TypeIdentifier& top = xtypes_view(info).complete.typeid_with_size.type_id;
  if (top._d == DDS_XTypes_TK_NONE) {
    throw Error("the type information has no complete type identifier (names are unknown)");
  }
  std::vector<std::unique_ptr<dds_typeobj_t, TypeObjFree>> held;
  const TypeObjectLookup lookup =
      [&](const DDS_XTypes_TypeIdentifier& id) -> const DDS_XTypes_TypeObject* {
    dds_typeobj_t* obj = nullptr;
    const dds_return_t rc = dds_get_typeobj(entity, as_dds_typeid(id), timeout.count(), &obj);
    if (rc != DDS_RETCODE_OK || obj == nullptr) {
      throw Error("dds_get_typeobj for " + describe(id) + ": " + dds_strretcode(rc));
    }
    held.emplace_back(obj);
    return reinterpret_cast<const DDS_XTypes_TypeObject*>(obj);
  };
  return library_from_type_objects(top, lookup);
}

TypeLibrary library_from_entity(dds_entity_t topic_reader_or_writer) {
  dds_typeinfo_t* raw = nullptr;
  const dds_return_t rc = dds_get_typeinfo(topic_reader_or_writer, &raw);
  if (rc != DDS_RETCODE_OK) throw Error(std::string("dds_get_typeinfo: ") + dds_strretcode(rc));
  const std::unique_ptr<dds_typeinfo_t, TypeInfoFree> info(raw);
  const dds_entity_t participant = dds_get_participant(topic_reader_or_writer);
  if (participant < 0) {
    throw Error(std::string("dds_get_participant: ") + dds_strretcode(participant));
  }
  return library_from_typeinfo(participant, info.get(), std::chrono::nanoseconds(0));
}

}  // namespace armstack::dyntype
