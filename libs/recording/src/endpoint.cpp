#include "armstack/recording/endpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "armstack/dds/qos.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/typeobject.hpp"

namespace armstack::recording {

namespace {
std::string to_hex(const unsigned char* data, uint32_t size) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  if (data == nullptr) return out;
  out.reserve(size_t{2} * size);
  for (uint32_t i = 0; i < size; ++i) {
    out += kDigits[data[i] >> 4];
    out += kDigits[data[i] & 0xf];
  }
  return out;
}
}  // namespace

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

DiscoveredType create_topic_for(dds_entity_t pp, dds_builtintopic_endpoint_t& ep,
                                std::chrono::milliseconds timeout, bool compiled_fallback) {
  const std::string name = ep.topic_name != nullptr ? ep.topic_name : "";
  const dds_typeinfo_t* type_info = nullptr;
  (void)dds_builtintopic_get_endpoint_type_info(&ep, &type_info);
  DiscoveredType out;
  const dds_topic_descriptor_t* compiled =
      ep.type_name != nullptr ? dds::compiled_descriptor(ep.type_name) : nullptr;
  const dds_topic_descriptor_t* fallback = compiled_fallback ? compiled : nullptr;
  dds_topic_descriptor_t* desc = nullptr;
  if (type_info != nullptr) {
    const dds_return_t rc = dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, pp, type_info,
                                                        DDS_MSECS(timeout.count()), &desc);
    // Cyclone 0.10.2 builds no descriptor for some types it announces
    // (armstack::ServiceHealth: "unsupported").
    if (rc != DDS_RETCODE_OK && fallback == nullptr) {
      throw std::runtime_error("type lookup of " + name + " failed: " + dds_strretcode(rc));
    }
    if (rc != DDS_RETCODE_OK) desc = nullptr;
  }
  if (desc != nullptr) {
    // Kept in a recording so a replay can announce the same type information.
    out.type_information = to_hex(desc->type_information.data, desc->type_information.sz);
    out.type_mapping = to_hex(desc->type_mapping.data, desc->type_mapping.sz);
    out.topic = dds_create_topic(pp, desc, name.c_str(), nullptr, nullptr);
    dds_delete_topic_descriptor(desc);
    if (out.topic < 0) throw std::runtime_error("cannot create topic " + name);
    try {
      out.library = dyntype::library_from_typeinfo(pp, type_info, timeout);
    } catch (...) {
      (void)dds_delete(out.topic);
      throw;
    }
    return out;
  }
  out.topic = dds_find_topic(DDS_FIND_SCOPE_LOCAL_DOMAIN, pp, name.c_str(), nullptr, 0);
  if (out.topic <= 0) {
    if (compiled == nullptr) {
      throw std::runtime_error("the writer of " + name +
                               " sends no type information, and its type is not one armstack "
                               "knows");
    }
    out.topic = dds_create_topic(pp, compiled, name.c_str(), nullptr, nullptr);
    if (out.topic < 0) throw std::runtime_error("cannot create topic " + name);
    out.type_information = to_hex(compiled->type_information.data, compiled->type_information.sz);
    out.type_mapping = to_hex(compiled->type_mapping.data, compiled->type_mapping.sz);
  }
  try {
    out.library = dyntype::library_from_entity(out.topic);
  } catch (...) {
    (void)dds_delete(out.topic);
    throw;
  }
  return out;
}

}  // namespace armstack::recording
