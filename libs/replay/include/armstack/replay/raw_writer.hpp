#pragma once
// A DDS writer that publishes already-serialized samples (as recorded in an
// MCAP "cdr" channel, 4-byte encapsulation header included) unchanged.
//
// Cyclone 0.10.2 exports no way to get the sertype of a compiled type by
// name, so the topic is created with a small custom sertype/serdata whose
// type name is the recorded one and whose serialized form is exactly the
// recorded bytes. Readers of the compiled type (here or in other processes)
// and other DDS implementations match by type name.
//
// Type information: the sertype announces the TypeInformation/TypeMapping
// the recorder kept in the channel metadata (RawWriterOptions), so tools
// that discover types from a writer (`armstack topic echo`, a second
// recorder) see replayed topics as they saw the original. A log without them
// still replays: in 0.10.2 a reader with type information matches a writer
// without it by type name alone (tested in tests/integration/test_replay.cpp).
//
// Keys: for keyed topics the key fields (top-level @key members; uint32 and
// string in the armstack types; any integer, boolean, enum or string, and
// structs of them: a struct's @key members, or all its members when none is
// marked) are read from each sample with the dyntype model, so Cyclone
// keeps one instance per key (keep-last history per instance, as the
// original writer did) and the DDSI key hash is the standard one
// (big-endian XCDR2 key stream, MD5 when the key's maximum size exceeds 16
// bytes; tested against Cyclone's own for compiled types).
#include <dds/dds.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "armstack/dds/qos.hpp"
#include "armstack/dyntype/model.hpp"
#include "armstack/log/records.hpp"

namespace armstack::replay {

// The writer QoS a recorded channel asks for (the contract's metadata keys
// "dds.reliability", "dds.durability", "dds.history_depth", "dds.deadline_ns",
// "dds.liveliness_lease_ns"; depth 0 = keep-all, as the recorder writes it);
// missing keys keep the defaults (reliable, volatile, depth 1). Throws
// std::invalid_argument naming a bad value.
dds::QosProfile qos_from_metadata(const log::StringMap& metadata);
// "dds.keyed" == "true".
bool keyed_from_metadata(const log::StringMap& metadata);

// Extracts the key of a serialized sample as the big-endian XCDR2 key stream
// (what the DDSI key hash is computed from).
class KeyExtractor {
 public:
  // Throws dyntype::Error when the top-level struct has no @key member or a
  // key (or a key struct's member) is not an integer, boolean, enum, string
  // or struct.
  explicit KeyExtractor(const dyntype::TypeLibrary& library);
  [[nodiscard]] std::vector<uint8_t> key_stream(std::span<const uint8_t> sample) const;
  // True when the key stream may exceed 16 bytes, so the key hash is its MD5.
  [[nodiscard]] bool hash_with_md5() const { return md5_; }
  // The type it was made for, as IDL: equal IDL, equal keys.
  [[nodiscard]] const std::string& type_idl() const { return idl_; }

  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
  bool md5_ = false;
  std::string idl_;
};

struct RawWriterOptions {
  std::string topic;
  std::string type_name;  // e.g. "armstack::JointState"
  dds::QosProfile qos;
  // Keyed topics: the extractor; nullopt = keyless topic.
  std::optional<KeyExtractor> key;
  // Advertised data representation: XCDR1 for what Cyclone writes for @final
  // types (encapsulation 00 00/00 01), XCDR2 otherwise.
  dds_data_representation_id_t representation = DDS_DATA_REPRESENTATION_XCDR1;
  // XCDR2-serialized TypeInformation and TypeMapping as the recorder found
  // them (channel metadata dds.type_information / dds.type_mapping). With
  // them the writer announces the type like the original writer did, so a
  // generic recorder or `topic echo` can discover it; without, compiled
  // readers still match by type name.
  std::vector<uint8_t> type_information, type_mapping;
};

// The data representation a serialized sample's encapsulation header names.
dds_data_representation_id_t representation_of(std::span<const std::byte> sample);

class RawWriter {
 public:
  RawWriter(dds_entity_t participant, RawWriterOptions options);
  ~RawWriter();
  RawWriter(const RawWriter&) = delete;
  RawWriter& operator=(const RawWriter&) = delete;

  // Publishes `sample` byte for byte with `source_time_ns` as its source
  // timestamp. Throws dds::Error on failure; dyntype::Error (a DecodeError
  // when the bytes are at fault) when a keyed sample's key cannot be read.
  void write(std::span<const std::byte> sample, int64_t source_time_ns);
  // The same, taking over `sample` instead of copying it; reserve
  // buffer_size(n) for it and the padding costs no reallocation.
  void write(std::vector<uint8_t>&& sample, int64_t source_time_ns);
  // The bytes a sample of `size` takes once padded to 4, as to_ser_ref may ask.
  static size_t buffer_size(size_t size) { return (size + 3u) & ~size_t{3}; }

  [[nodiscard]] uint32_t matched() const;
  // The sertype the topic uses: this writer's own, or an equal one the
  // domain already had.
  [[nodiscard]] const struct ddsi_sertype* sertype() const { return sertype_; }
  // Waits until every matched reliable reader has acknowledged everything.
  bool wait_for_acks(std::chrono::nanoseconds timeout) const;
  [[nodiscard]] dds_entity_t handle() const { return writer_; }
  [[nodiscard]] const std::string& topic() const { return options_.topic; }

 private:
  RawWriterOptions options_;
  struct ddsi_sertype* sertype_ = nullptr;  // owned by the topic
  dds_entity_t topic_ = 0;
  dds_entity_t writer_ = 0;
};

}  // namespace armstack::replay
