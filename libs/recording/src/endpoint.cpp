#include "armstack/recording/endpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "armstack/dds/qos.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"

namespace armstack::recording {

WriterQos writer_qos_from(const dds_qos_t* qos) {
  WriterQos w;
  if (qos == nullptr) return w;
  dds_reliability_kind_t rel{};
  dds_duration_t blocking = 0;
  if (dds_qget_reliability(qos, &rel, &blocking)) w.reliable = rel == DDS_RELIABILITY_RELIABLE;
  dds_durability_kind_t dur{};
  if (dds_qget_durability(qos, &dur)) w.transient_local = dur != DDS_DURABILITY_VOLATILE;
  dds_history_kind_t hist{};
  int32_t depth = 1;
  if (dds_qget_history(qos, &hist, &depth)) {
    w.keep_all = hist == DDS_HISTORY_KEEP_ALL;
    w.depth = w.keep_all ? 0 : depth;
  }
  dds_duration_t deadline = DDS_INFINITY;
  if (dds_qget_deadline(qos, &deadline) && deadline != DDS_INFINITY) w.deadline_ns = deadline;
  dds_liveliness_kind_t live{};
  dds_duration_t lease = DDS_INFINITY;
  if (dds_qget_liveliness(qos, &live, &lease) && lease != DDS_INFINITY) {
    w.liveliness_lease_ns = lease;
  }
  w.partitions = dds::partitions_of(qos);
  return w;
}

log::StringMap channel_metadata(const std::string& type_name, const WriterQos& qos, bool keyed) {
  log::StringMap m{
      {"dds.type_name", type_name},
      {"dds.reliability", qos.reliable ? "reliable" : "best_effort"},
      {"dds.durability", qos.transient_local ? "transient_local" : "volatile"},
      {"dds.history_depth", std::to_string(qos.keep_all ? 0 : qos.depth)},
      {"dds.keyed", keyed ? "true" : "false"},
  };
  if (qos.deadline_ns) m["dds.deadline_ns"] = std::to_string(*qos.deadline_ns);
  if (qos.liveliness_lease_ns) {
    m["dds.liveliness_lease_ns"] = std::to_string(*qos.liveliness_lease_ns);
  }
  if (!qos.partitions.empty()) {
    std::string list;
    for (const auto& p : qos.partitions) list += (list.empty() ? "" : ",") + p;
    m["dds.partitions"] = list;
  }
  return m;
}

dds_qos_t* reader_qos_for(const WriterQos& writer, int32_t min_depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, writer.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(
      q, writer.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (writer.reliable) {
    // The listener empties the reader at once; keep-all only makes a slow
    // moment back-pressure the writer instead of overwriting samples.
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  } else {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, std::max(writer.depth, min_depth));
  }
  // Every partition, the default one included: one reader takes a topic's
  // samples from all its writers (motor commands travel per joint).
  dds::set_every_partition(q);
  return q;
}

bool is_keyed(const dyntype::TypeLibrary& library) {
  for (const auto& m : library.top().members) {
    if (m.key) return true;
  }
  return false;
}

namespace {
bool is_stamp(const dyntype::StructType& s) {
  using dyntype::Primitive;
  using dyntype::TypeRef;
  return s.members.size() >= 2 && s.members[0].type == TypeRef::primitive(Primitive::int64) &&
         s.members[1].name == "seq" && s.members[1].type == TypeRef::primitive(Primitive::uint64);
}
}  // namespace

std::optional<StampLayout> stamp_layout(const dyntype::TypeLibrary& library) {
  try {
    const auto& top = library.top();
    if (top.members.empty() || top.extensibility == dyntype::Extensibility::mutable_) {
      return std::nullopt;
    }
    const dyntype::TypeRef& first = library.resolve(top.members[0].type);
    // armstack::Stamp: the name before the IDL became portable (recordings
    // made then); OMG IDL takes `Stamp stamp` for a clash of names.
    if (first.kind() != dyntype::TypeRef::Kind::named ||
        (first.name() != "armstack::SampleStamp" && first.name() != "armstack::Stamp")) {
      return std::nullopt;
    }
    const auto* stamp = std::get_if<dyntype::StructType>(&library.at(first.name()));
    if (stamp == nullptr || !is_stamp(*stamp) ||
        stamp->extensibility == dyntype::Extensibility::mutable_) {
      return std::nullopt;
    }
    return StampLayout{top.extensibility == dyntype::Extensibility::appendable,
                       stamp->extensibility == dyntype::Extensibility::appendable};
  } catch (const dyntype::Error&) {
    return std::nullopt;
  }
}

std::optional<uint64_t> read_seq(std::span<const uint8_t> prefix, const StampLayout& layout) {
  if (prefix.size() < 4) return std::nullopt;
  const auto encapsulation = dyntype::plain_encapsulation((unsigned{prefix[0]} << 8) | prefix[1]);
  if (!encapsulation) return std::nullopt;
  const bool little = encapsulation->little_endian;
  const bool xcdr2 = encapsulation->xcdr2;
  size_t off = 4;
  if (xcdr2 && layout.top_appendable) off += 4;
  if (xcdr2 && layout.stamp_appendable) off += 4;
  off += 8;  // source_time_ns: int64, aligned (8 in XCDR1, 4 in XCDR2) at the body's start
  if (prefix.size() < off + 8) return std::nullopt;
  uint64_t v = 0;
  for (size_t i = 0; i < 8; ++i) {
    const uint64_t b = prefix[off + (little ? 7 - i : i)];
    v = (v << 8) | b;
  }
  return v;
}

TopicFilter::TopicFilter(const std::string& include, const std::string& exclude) {
  auto make = [](const std::string& re, const char* what) {
    try {
      return std::regex(re, std::regex::ECMAScript | std::regex::optimize);
    } catch (const std::regex_error& e) {
      throw std::invalid_argument(std::string("bad ") + what + " regex '" + re + "': " + e.what());
    }
  };
  if (!include.empty()) include_ = make(include, "include");
  if (!exclude.empty()) exclude_ = make(exclude, "exclude");
}

bool TopicFilter::matches(const std::string& topic) const {
  if (include_ && !std::regex_match(topic, *include_)) return false;
  if (exclude_ && std::regex_match(topic, *exclude_)) return false;
  return true;
}

std::string split_file_name(const std::string& base, unsigned index) {
  std::string stem = base;
  if (stem.size() >= 5 && stem.compare(stem.size() - 5, 5, ".mcap") == 0) {
    stem.resize(stem.size() - 5);
  }
  char suffix[32];
  std::snprintf(suffix, sizeof suffix, "_%04u.mcap", index);
  return stem + suffix;
}

std::string guid_hex(const dds_guid_t& guid) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(32);
  for (uint8_t b : guid.v) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

}  // namespace armstack::recording
