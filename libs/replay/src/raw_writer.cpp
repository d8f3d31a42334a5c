#include "armstack/replay/raw_writer.hpp"

#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/ddsi_typelib.h>
#include <dds/ddsrt/heap.h>
#include <dds/ddsrt/md5.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/error.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"

namespace armstack::replay {

namespace {

std::optional<std::string> get(const log::StringMap& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end()) return std::nullopt;
  return it->second;
}

int64_t parse_int(const std::string& key, const std::string& text) {
  try {
    size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    throw std::invalid_argument("channel metadata " + key + ": not an integer: '" + text + "'");
  }
}

}  // namespace

dds::QosProfile qos_from_metadata(const log::StringMap& metadata) {
  dds::QosProfile p;
  p.name = "replay";
  if (auto v = get(metadata, "dds.reliability")) {
    if (*v == "reliable") {
      p.reliability = dds::Reliability::reliable;
    } else if (*v == "best_effort") {
      p.reliability = dds::Reliability::best_effort;
    } else {
      throw std::invalid_argument("channel metadata dds.reliability: '" + *v + "'");
    }
  }
  if (auto v = get(metadata, "dds.durability")) {
    if (*v == "volatile") {
      p.durability = dds::Durability::volatile_;
    } else if (*v == "transient_local") {
      p.durability = dds::Durability::transient_local;
    } else {
      throw std::invalid_argument("channel metadata dds.durability: '" + *v + "'");
    }
  }
  if (auto v = get(metadata, "dds.history_depth")) {
    const int64_t depth = parse_int("dds.history_depth", *v);
    if (depth < 0 || depth > std::numeric_limits<int32_t>::max()) {
      throw std::invalid_argument("channel metadata dds.history_depth out of range: " + *v +
                                  " (0 = keep-all, else a keep-last depth)");
    }
    // The recorder writes 0 for a keep-all writer.
    p.keep_all = depth == 0;
    if (depth > 0) p.history_depth = static_cast<int32_t>(depth);
  }
  if (auto v = get(metadata, "dds.deadline_ns")) {
    const int64_t ns = parse_int("dds.deadline_ns", *v);
    if (ns > 0) p.deadline = std::chrono::nanoseconds(ns);
  }
  if (auto v = get(metadata, "dds.partitions")) {
    size_t start = 0;
    while (start <= v->size()) {
      const size_t comma = v->find(',', start);
      const std::string name =
          v->substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (!name.empty()) p.partitions.push_back(name);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (auto v = get(metadata, "dds.liveliness_lease_ns")) {
    const int64_t ns = parse_int("dds.liveliness_lease_ns", *v);
    if (ns > 0) p.liveliness_lease = std::chrono::nanoseconds(ns);
  }
  return p;
}

bool keyed_from_metadata(const log::StringMap& metadata) {
  return get(metadata, "dds.keyed").value_or("false") == "true";
}

dds_data_representation_id_t representation_of(std::span<const std::byte> sample) {
  if (sample.size() < 2) return DDS_DATA_REPRESENTATION_XCDR1;
  const auto id = static_cast<unsigned>(sample[1]);
  // 0x00/0x01 CDR_BE/LE and 0x02/0x03 PL_CDR: XCDR1; everything from 0x06 up: XCDR2.
  return id <= 3 ? DDS_DATA_REPRESENTATION_XCDR1 : DDS_DATA_REPRESENTATION_XCDR2;
}

// ---------------------------------------------------------------------------
// Key extraction

namespace {
// "cell.row" for {"cell", "row"}.
std::string dotted(const std::vector<std::string>& path) {
  std::string out;
  for (const auto& p : path) out += (out.empty() ? "" : ".") + p;
  return out;
}
}  // namespace

struct KeyExtractor::Impl {
  struct Key {
    std::vector<std::string> path;  // member names from the top-level struct to the field
    enum class Kind { integer, boolean, enumeration, string } kind = Kind::integer;
    uint32_t size = 4;  // integers and enums: bytes on the wire
    bool is_signed = false;
    std::map<std::string, int32_t> enumerators;
  };
  dyntype::Codec codec;
  std::vector<Key> keys;  // the key's fields in key-stream order
  uint64_t max_size = 0;  // of the key stream, for the MD5 decision
  explicit Impl(const dyntype::TypeLibrary& lib) : codec(lib) {}

  // Adds `member` (of type `type`) under `path`: a leaf field, or a struct
  // whose @key members (all of its members when none is marked) are the key,
  // recursively, in declaration order.
  void add(const dyntype::TypeLibrary& library, std::vector<std::string> path,
           const dyntype::TypeRef& declared) {
    const std::string where = "key member " + dotted(path) + " of " + library.top_level;
    const dyntype::TypeRef& t = library.resolve(declared);
    using K = dyntype::TypeRef::Kind;
    using P = dyntype::Primitive;
    Key key;
    key.path = std::move(path);
    if (t.kind() == K::string) {
      key.kind = Key::Kind::string;
      max_size = (max_size + 3) / 4 * 4;
      max_size += t.bound() == 0 ? std::numeric_limits<uint32_t>::max() : 4u + t.bound() + 1u;
    } else if (t.kind() == K::primitive && t.primitive_kind() != P::float32 &&
               t.primitive_kind() != P::float64) {
      key.kind = t.primitive_kind() == P::boolean ? Key::Kind::boolean : Key::Kind::integer;
      key.size = dyntype::wire_size(t.primitive_kind());
      key.is_signed = t.primitive_kind() == P::int8 || t.primitive_kind() == P::int16 ||
                      t.primitive_kind() == P::int32 || t.primitive_kind() == P::int64 ||
                      t.primitive_kind() == P::char8;
      const uint32_t align = std::min(key.size, 4u);
      max_size = (max_size + align - 1) / align * align + key.size;
    } else if (t.kind() == K::named) {
      const dyntype::TypeDef& def = library.at(t.name());
      if (const auto* e = std::get_if<dyntype::EnumType>(&def)) {
        key.kind = Key::Kind::enumeration;
        key.size = e->bit_bound <= 8 ? 1 : e->bit_bound <= 16 ? 2 : 4;
        for (const auto& en : e->enumerators) key.enumerators[en.name] = en.value;
        max_size = (max_size + key.size - 1) / key.size * key.size + key.size;
      } else if (const auto* st = std::get_if<dyntype::StructType>(&def)) {
        const bool marked = std::any_of(st->members.begin(), st->members.end(),
                                        [](const dyntype::Member& m) { return m.key; });
        for (const dyntype::Member& m : st->members) {
          if (marked && !m.key) continue;
          std::vector<std::string> inner = key.path;
          inner.push_back(m.name);
          add(library, std::move(inner), m.type);
        }
        return;
      } else {
        throw dyntype::Error(where + ": type " + t.to_string() + " is not supported as a key");
      }
    } else {
      throw dyntype::Error(where + ": type " + t.to_string() +
                           " is not supported as a key (integers, booleans, enums, strings and "
                           "structs of them are)");
    }
    keys.push_back(std::move(key));
  }
};

KeyExtractor::KeyExtractor(const dyntype::TypeLibrary& library) {
  auto impl = std::make_shared<Impl>(library);
  for (const dyntype::Member& m : library.top().members) {
    if (m.key) impl->add(library, {m.name}, m.type);
  }
  if (impl->keys.empty()) throw dyntype::Error(library.top_level + " has no @key member");
  md5_ = impl->max_size > 16;
  idl_ = dyntype::to_idl(library);
  impl_ = std::move(impl);
}

std::vector<uint8_t> KeyExtractor::key_stream(std::span<const uint8_t> sample) const {
  const nlohmann::ordered_json value = impl_->codec.to_json(sample);
  // XCDR1 aligns 8-byte integers to 8, XCDR2 to 4.
  const bool xcdr2 = sample.size() >= 2 && sample[1] > 3;
  std::vector<uint8_t> out;
  auto align = [&](size_t a) {
    while (out.size() % a != 0) out.push_back(0);
  };
  auto put_be = [&](uint64_t v, uint32_t size) {
    for (uint32_t i = 0; i < size; ++i) {
      out.push_back(static_cast<uint8_t>(v >> (8 * (size - 1 - i))));
    }
  };
  for (const Impl::Key& key : impl_->keys) {
    try {
      const nlohmann::ordered_json* field = &value;
      for (const std::string& name : key.path) field = &field->at(name);
      switch (key.kind) {
        case Impl::Key::Kind::string: {
          const std::string s = field->get<std::string>();
          align(4);
          put_be(s.size() + 1, 4);
          out.insert(out.end(), s.begin(), s.end());
          out.push_back(0);
          break;
        }
        case Impl::Key::Kind::boolean:
          out.push_back(field->get<bool>() ? 1 : 0);
          break;
        case Impl::Key::Kind::enumeration: {
          const int32_t v = field->is_string() ? key.enumerators.at(field->get<std::string>())
                                               : field->get<int32_t>();
          align(key.size);
          put_be(static_cast<uint32_t>(v), key.size);
          break;
        }
        case Impl::Key::Kind::integer: {
          const uint64_t v =
              key.is_signed ? static_cast<uint64_t>(field->get<int64_t>()) : field->get<uint64_t>();
          align(key.size == 8 && !xcdr2 ? 8 : std::min(key.size, 4u));
          put_be(v, key.size);
          break;
        }
      }
    } catch (const nlohmann::json::exception& e) {
      // A decoded sample without the field, or of another shape: no byte
      // offset to name, but as bad as bytes that do not decode. (The codec
      // already refuses enum values that are not enumerators.)
      throw dyntype::Error("key field " + dotted(key.path) + " not readable: " + e.what());
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// The raw sertype and serdata

namespace {

struct RawSertype {
  ddsi_sertype c;  // first: Cyclone casts between the two
  std::optional<KeyExtractor> key;
  std::vector<uint8_t> type_information, type_mapping;  // empty: none announced
};

bool same_key(const std::optional<KeyExtractor>& a, const std::optional<KeyExtractor>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || a->type_idl() == b->type_idl();
}

struct RawSerdata {
  ddsi_serdata c;              // first: Cyclone casts between the two
  std::vector<uint8_t> bytes;  // padded to a multiple of 4 (to_ser_ref may ask for it)
  uint32_t size = 0;           // the recorded size
  std::vector<uint8_t> key;    // big-endian key stream; empty for keyless topics
};

const RawSertype* raw(const ddsi_sertype* t) {
  return reinterpret_cast<const RawSertype*>(t);
}
const RawSerdata* raw(const ddsi_serdata* d) {
  return reinterpret_cast<const RawSerdata*>(d);
}

uint32_t fnv1a(const std::vector<uint8_t>& bytes) {
  uint32_t h = 2166136261u;
  for (uint8_t b : bytes) h = (h ^ b) * 16777619u;
  return h;
}

// Builds a serdata from contiguous bytes; computes the key for keyed types.
RawSerdata* make_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind,
                         std::vector<uint8_t> bytes, uint32_t size) {
  auto* d = new RawSerdata();
  ddsi_serdata_init(&d->c, type, kind);
  d->size = size;
  d->bytes = std::move(bytes);
  d->bytes.resize(RawWriter::buffer_size(size), 0);
  const RawSertype* st = raw(type);
  if (st->key) {
    try {
      d->key = st->key->key_stream(std::span<const uint8_t>(d->bytes.data(), size));
    } catch (...) {
      delete d;
      throw;
    }
  }
  d->c.hash = type->serdata_basehash ^ fnv1a(d->key);
  return d;
}

// --- serdata ops

bool sd_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) {
  return raw(a)->key == raw(b)->key;
}
uint32_t sd_get_size(const ddsi_serdata* d) {
  return raw(d)->size;
}
ddsi_serdata* sd_from_ser(const ddsi_sertype*, ddsi_serdata_kind, const nn_rdata*, size_t) {
  return nullptr;  // never a reader of this type: no network input
}
ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind,
                              ddsrt_msg_iovlen_t niov, const ddsrt_iovec_t* iov, size_t size) {
  std::vector<uint8_t> bytes;
  bytes.reserve(size);
  for (ddsrt_msg_iovlen_t i = 0; i < niov; ++i) {
    const auto* p = static_cast<const uint8_t*>(iov[i].iov_base);
    bytes.insert(bytes.end(), p, p + iov[i].iov_len);
  }
  bytes.resize(size);
  try {
    return &make_serdata(type, kind, std::move(bytes), static_cast<uint32_t>(size))->c;
  } catch (...) {
    return nullptr;
  }
}
ddsi_serdata* sd_from_keyhash(const ddsi_sertype*, const ddsi_keyhash*) {
  return nullptr;
}
ddsi_serdata* sd_from_sample(const ddsi_sertype*, ddsi_serdata_kind, const void*) {
  return nullptr;  // only RawWriter::write creates samples
}
void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, raw(d)->bytes.data() + off, sz);
}
ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<uint8_t*>(raw(d)->bytes.data() + off);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}
void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) {
  ddsi_serdata_unref(d);
}
bool sd_to_sample(const ddsi_serdata*, void*, void**, void*) {
  return false;
}
// The tkmap keeps this for the instance: the sample itself is a valid key holder.
ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  return ddsi_serdata_ref(d);
}
bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) {
  return false;
}
void sd_free(ddsi_serdata* d) {
  delete reinterpret_cast<RawSerdata*>(d);
}
size_t sd_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  return static_cast<size_t>(std::snprintf(buf, size, "(raw %u bytes)", raw(d)->size));
}
void sd_get_keyhash(const ddsi_serdata* d, ddsi_keyhash* buf, bool force_md5) {
  const RawSerdata* r = raw(d);
  const RawSertype* st = raw(d->type);
  std::memset(buf->value, 0, sizeof buf->value);
  if (force_md5 || (st->key && st->key->hash_with_md5())) {
    ddsrt_md5_state_t md5;
    ddsrt_md5_init(&md5);
    ddsrt_md5_append(&md5, r->key.data(), static_cast<uint32_t>(r->key.size()));
    ddsrt_md5_finish(&md5, buf->value);
  } else {
    std::memcpy(buf->value, r->key.data(), std::min<size_t>(r->key.size(), 16));
  }
}

const ddsi_serdata_ops kSerdataOps = [] {
  ddsi_serdata_ops ops{};
  ops.eqkey = sd_eqkey;
  ops.get_size = sd_get_size;
  ops.from_ser = sd_from_ser;
  ops.from_ser_iov = sd_from_ser_iov;
  ops.from_keyhash = sd_from_keyhash;
  ops.from_sample = sd_from_sample;
  ops.to_ser = sd_to_ser;
  ops.to_ser_ref = sd_to_ser_ref;
  ops.to_ser_unref = sd_to_ser_unref;
  ops.to_sample = sd_to_sample;
  ops.to_untyped = sd_to_untyped;
  ops.untyped_to_sample = sd_untyped_to_sample;
  ops.free = sd_free;
  ops.print = sd_print;
  ops.get_keyhash = sd_get_keyhash;
  return ops;
}();

// --- sertype ops: there are no application samples of this type.

void st_free(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete reinterpret_cast<RawSertype*>(t);
}
void st_zero_samples(const ddsi_sertype*, void*, size_t) {}
void st_realloc_samples(void** ptrs, const ddsi_sertype*, void*, size_t, size_t count) {
  for (size_t i = 0; i < count; ++i) ptrs[i] = nullptr;
}
void st_free_samples(const ddsi_sertype*, void**, size_t, dds_free_op_t) {}
// Type information from the recorded blobs, deserialized per call like
// Cyclone's own sertypes do (the caller owns the result).
// `deser` applied to the recorded bytes; nullptr when there are none.
template <class T>
T* deserialized(const std::vector<uint8_t>& bytes, T* (*deser)(const ddsi_sertype_cdr_data_t*)) {
  if (bytes.empty()) return nullptr;
  const ddsi_sertype_cdr_data_t blob{static_cast<uint32_t>(bytes.size()),
                                     const_cast<uint8_t*>(bytes.data())};
  return deser(&blob);
}
ddsi_typeinfo_t* st_type_info(const ddsi_sertype* t) {
  return deserialized(reinterpret_cast<const RawSertype*>(t)->type_information,
                      ddsi_typeinfo_deser);
}
ddsi_typemap_t* st_type_map(const ddsi_sertype* t) {
  return deserialized(reinterpret_cast<const RawSertype*>(t)->type_mapping, ddsi_typemap_deser);
}
ddsi_typeid_t* st_type_id(const ddsi_sertype* t, ddsi_typeid_kind_t kind) {
  ddsi_typeinfo_t* info = st_type_info(t);
  if (info == nullptr) return nullptr;
  ddsi_typeid_t* id = ddsi_typeinfo_typeid(info, kind);
  ddsi_typeinfo_fini(info);
  ddsrt_free(info);
  return id;
}

// Cyclone compares name, keyedness and ops already. A topic created with an
// equal sertype shares the one the domain has, so two channels that give
// one type name different type information (two versions of a type) or
// different keys must not be equal: each announces its own.
bool st_equal(const ddsi_sertype* a, const ddsi_sertype* b) {
  const auto* x = reinterpret_cast<const RawSertype*>(a);
  const auto* y = reinterpret_cast<const RawSertype*>(b);
  return x->type_information == y->type_information && x->type_mapping == y->type_mapping &&
         same_key(x->key, y->key);
}
uint32_t st_hash(const ddsi_sertype* t) {
  return fnv1a(reinterpret_cast<const RawSertype*>(t)->type_information);
}

const ddsi_sertype_ops kSertypeOps = [] {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;
  ops.free = st_free;
  ops.zero_samples = st_zero_samples;
  ops.realloc_samples = st_realloc_samples;
  ops.free_samples = st_free_samples;
  ops.equal = st_equal;
  ops.hash = st_hash;
  // Return nullptr when the recording has no type information (then
  // readers match by type name only, see header).
  ops.type_id = st_type_id;
  ops.type_map = st_type_map;
  ops.type_info = st_type_info;
  // derive_sertype: none, so the writer uses this sertype for every
  // representation and the recorded bytes go out as they are.
  return ops;
}();

}  // namespace

RawWriter::RawWriter(dds_entity_t participant, RawWriterOptions options)
    : options_(std::move(options)) {
  auto* st = new RawSertype();
  const bool keyless = !options_.key.has_value();
  ddsi_sertype_init(&st->c, options_.type_name.c_str(), &kSertypeOps, &kSerdataOps, keyless);
  st->c.allowed_data_representation = DDS_DATA_REPRESENTATION_RESTRICT_DEFAULT;
  st->key = options_.key;
  st->type_information = options_.type_information;
  st->type_mapping = options_.type_mapping;
  ddsi_sertype* sertype = &st->c;
  topic_ = dds_create_topic_sertype(participant, options_.topic.c_str(), &sertype, nullptr, nullptr,
                                    nullptr);
  if (topic_ < 0) {
    st_free(&st->c);
    dds::check_endpoint(topic_, participant, dds::EndpointRole::topic, options_.topic);
  }
  sertype_ = sertype;  // may be an equal sertype the domain already had
  const dds::Qos qos(options_.qos, dds::EndpointKind::writer);
  dds_qos_t* q = dds_create_qos();
  dds_copy_qos(q, qos.get());
  dds_qset_data_representation(q, 1, &options_.representation);
  writer_ = dds_create_writer(participant, topic_, q, nullptr);
  dds_delete_qos(q);
  if (writer_ < 0) {
    const dds_entity_t rc = writer_;
    (void)dds_delete(topic_);
    dds::check_endpoint(rc, participant, dds::EndpointRole::writer, options_.topic, qos.get());
  }
}

RawWriter::~RawWriter() {
  if (writer_ > 0) (void)dds_delete(writer_);
  if (topic_ > 0) (void)dds_delete(topic_);
}

void RawWriter::write(std::span<const std::byte> sample, int64_t source_time_ns) {
  std::vector<uint8_t> bytes;
  bytes.reserve(buffer_size(sample.size()));
  const auto* p = reinterpret_cast<const uint8_t*>(sample.data());
  bytes.assign(p, p + sample.size());
  write(std::move(bytes), source_time_ns);
}

void RawWriter::write(std::vector<uint8_t>&& sample, int64_t source_time_ns) {
  const auto size = static_cast<uint32_t>(sample.size());
  RawSerdata* d = make_serdata(sertype_, SDK_DATA, std::move(sample), size);
  d->c.statusinfo = 0;
  d->c.timestamp.v = source_time_ns;
  // dds_forwardcdr keeps the timestamp and consumes the reference.
  dds::check(dds_forwardcdr(writer_, &d->c), "write " + options_.topic);
}

uint32_t RawWriter::matched() const {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

bool RawWriter::wait_for_acks(std::chrono::nanoseconds timeout) const {
  return dds_wait_for_acks(writer_, timeout.count()) == DDS_RETCODE_OK;
}

}  // namespace armstack::replay
