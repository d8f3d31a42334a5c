#pragma once
// Serialized samples (as Cyclone DDS delivers them: a 4-byte encapsulation
// header, then the data) decoded with a type from the model, and encoded back.
//
// Encodings: XCDR1 (CDR_BE 00 00, CDR_LE 00 01; what Cyclone writes for
// @final types) and XCDR2 plain/delimited (CDR2 00 06/07 or 00 10/11, D_CDR2
// 00 08/09 or 00 14/15; what Cyclone writes for @appendable types).
// Parameter-list encodings (@mutable types) are not supported.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "armstack/dyntype/model.hpp"

namespace armstack::dyntype {

// What a serialized sample's 2-byte encapsulation id says: the CDR version
// and byte order of a representation the Codec reads (plain and delimited
// XCDR1/XCDR2); nullopt for parameter lists (@mutable) and unknown ids.
struct Encapsulation {
  bool xcdr2 = false;
  bool little_endian = true;
};
std::optional<Encapsulation> plain_encapsulation(unsigned id);

// One sample flattened for CSV: column names like "stamp.source_time_ns",
// "positions[0]", "m[1][2]", values as text (booleans true/false, enums by
// name, floats in the shortest form that reads back exactly: nan, inf, -inf).
// Empty sequences give no columns.
struct FlatRow {
  std::vector<std::string> columns;
  std::vector<std::string> values;
};

enum class XcdrVersion : uint8_t { xcdr1 = 1, xcdr2 = 2 };

struct EncodeOptions {
  XcdrVersion version = XcdrVersion::xcdr1;
  bool big_endian = false;
};

// Decoder/encoder for the top-level struct of a type library.
//
// Decoding is strict and bounded: every read is checked against the bytes
// left (a DecodeError names the byte offset and the field), sequence and
// array lengths are checked against what the remaining bytes could hold
// before anything is allocated, bounds of strings and sequences are
// enforced, booleans must be 0 or 1, enum values must be enumerators, strings
// must end in their only NUL, nesting is limited to 100 levels. Bytes after the
// sample (alignment padding) are ignored.
//
// JSON: structs are objects in member order, arrays (nested for T[N][M]) and
// sequences are arrays, enums are their enumerator names, char is its byte
// value as a signed number (Cyclone 0.10.2 reports int8 as char), float32 is
// the double nearest its shortest decimal form (0.1f -> 0.1), NaN and
// infinities are JSON numbers that nlohmann dumps as null. Strings that are
// not valid UTF-8 get U+FFFD for the bad bytes (so dump() never throws).
class Codec {
 public:
  // Throws Error when the library does not validate or the top-level struct
  // uses what the codec cannot handle (a @mutable struct).
  explicit Codec(TypeLibrary library);

  [[nodiscard]] const TypeLibrary& library() const;

  [[nodiscard]] nlohmann::ordered_json to_json(std::span<const uint8_t> sample) const;
  [[nodiscard]] FlatRow to_row(std::span<const uint8_t> sample) const;

  // The inverse of to_json: every member must be present (unknown keys are an
  // error too); enums by name or value; char as a number or a one-character
  // string; null for a NaN float. Pads to a multiple of 4 as Cyclone does
  // (the header's last byte holds the padding count). Throws Error naming the
  // field path.
  [[nodiscard]] std::vector<uint8_t> encode(const nlohmann::ordered_json& value,
                                            const EncodeOptions& options = {}) const;
  [[nodiscard]] std::vector<uint8_t> encode(const nlohmann::json& value,
                                            const EncodeOptions& options = {}) const;

  struct Impl;

 private:
  std::shared_ptr<const Impl> impl_;
};

}  // namespace armstack::dyntype
