#include "armstack/dds/qos.hpp"

#include <algorithm>
#include <stdexcept>

#include "armstack/dds/entity.hpp"

namespace armstack::dds {

using std::chrono::milliseconds;

namespace {
std::vector<QosProfile>& mutable_profiles() {
  static std::vector<QosProfile> all = {
      {"command", Reliability::reliable, Durability::volatile_, 16, {}, {}, false, {}, {}},
      // A lost source is told from the health topic (DDS liveliness comes
      // back only with the writer's next sample: useless for a writer that
      // is quiet after a pause).
      {"trajectory", Reliability::reliable, Durability::volatile_, 4, {}, {}, false, {}, {}},
      {"control",
       Reliability::reliable,
       Durability::volatile_,
       1,
       milliseconds(20),
       {},
       false,
       {},
       {}},
      {"state",
       Reliability::reliable,
       Durability::volatile_,
       1,
       milliseconds(20),
       {},
       false,
       {},
       {}},
      {"status", Reliability::reliable, Durability::transient_local, 64, {}, {}, false, {}, {}},
      // Reliable: on a loaded host a receiver's socket overflows now and
      // then, and silence on this topic is how a lost stage is told.
      {"health",
       Reliability::reliable,
       Durability::volatile_,
       1,
       {},
       milliseconds(1000),
       false,
       {},
       {}},
      {"request", Reliability::reliable, Durability::volatile_, 16, {}, {}, false, {}, {}},
  };
  return all;
}
}  // namespace

const std::vector<QosProfile>& profiles() {
  return mutable_profiles();
}

QosProfile parse_profile_override(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("QoS override '" + spec + "' must look like NAME:key=value,…");
  }
  const std::string name = spec.substr(0, colon);
  QosProfile p = profile(name);  // throws for unknown names
  std::string rest = spec.substr(colon + 1);
  size_t start = 0;
  while (start <= rest.size()) {
    const size_t end = std::min(rest.find(',', start), rest.size());
    const std::string item = rest.substr(start, end - start);
    start = end + 1;
    if (item.empty()) continue;
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq),
                      value = eq == std::string::npos ? "" : item.substr(eq + 1);
    const auto number = [&] {
      try {
        size_t used = 0;
        const double v = std::stod(value, &used);
        if (used != value.size() || v < 0) throw std::invalid_argument("");
        return v;
      } catch (const std::exception&) {
        throw std::invalid_argument("QoS override " + name + ": " + key +
                                    " needs a number >= 0, got '" + value + "'");
      }
    };
    const auto ms = [&](double v) -> std::optional<std::chrono::nanoseconds> {
      if (v == 0) return std::nullopt;
      return std::chrono::nanoseconds(static_cast<int64_t>(v * 1e6));
    };
    if (key == "depth") {
      const double v = number();
      if (v < 1) throw std::invalid_argument("QoS override " + name + ": depth must be >= 1");
      p.history_depth = static_cast<int32_t>(v);
    } else if (key == "deadline_ms") {
      p.deadline = ms(number());
    } else if (key == "lease_ms") {
      p.liveliness_lease = ms(number());
    } else if (key == "reliability" && (value == "reliable" || value == "best_effort")) {
      p.reliability = value == "reliable" ? Reliability::reliable : Reliability::best_effort;
    } else if (key == "durability" && (value == "volatile" || value == "transient_local")) {
      p.durability = value == "volatile" ? Durability::volatile_ : Durability::transient_local;
    } else {
      throw std::invalid_argument(
          "QoS override " + name + ": unknown setting '" + item +
          "' (depth, deadline_ms, lease_ms, reliability=reliable|best_effort, "
          "durability=volatile|transient_local)");
    }
  }
  return p;
}

void override_profile(const std::string& spec) {
  const QosProfile p = parse_profile_override(spec);
  for (auto& existing : mutable_profiles()) {
    if (existing.name == p.name) existing = p;
  }
}

const QosProfile& profile(std::string_view name) {
  for (const auto& p : profiles()) {
    if (p.name == name) return p;
  }
  std::string known;
  for (const auto& p : profiles()) known += (known.empty() ? "" : ", ") + p.name;
  throw std::invalid_argument("unknown QoS profile '" + std::string(name) + "' (known: " + known +
                              ")");
}

std::vector<std::string> partitions_of(const dds_qos_t* qos) {
  std::vector<std::string> partitions;
  char** names = nullptr;
  uint32_t n = 0;
  if (qos != nullptr && dds_qget_partition(qos, &n, &names)) {
    for (uint32_t i = 0; i < n; ++i) {
      if (names[i][0] != '\0') partitions.emplace_back(names[i]);
      dds_free(names[i]);
    }
    dds_free(names);
  }
  return partitions;
}

Qos::Qos(const QosProfile& p, EndpointKind kind) : qos_(dds_create_qos()) {
  dds_qset_reliability(qos_,
                       p.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                              : DDS_RELIABILITY_BEST_EFFORT,
                       to_dds(milliseconds(100)));
  dds_qset_durability(qos_, p.durability == Durability::transient_local
                                ? DDS_DURABILITY_TRANSIENT_LOCAL
                                : DDS_DURABILITY_VOLATILE);
  const dds_history_kind_t history = p.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST;
  dds_qset_history(qos_, history, p.keep_all ? 0 : p.history_depth);
  if (p.durability == Durability::transient_local && kind == EndpointKind::writer) {
    // What a late joiner gets is the durability service's history, which
    // defaults to 1 sample per instance, not the writer's history depth.
    dds_qset_durability_service(qos_, 0, history, p.keep_all ? 0 : p.history_depth,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  }
  // A reader requesting a shorter deadline or liveliness lease than the
  // writer offers gets no data at all (e.g. when a deployment overrides the
  // writers' profile), so only writers carry them; readers keep the default
  // (infinite), which matches any writer, and judge staleness themselves
  // from when samples arrive.
  if (kind == EndpointKind::writer) {
    if (p.deadline) dds_qset_deadline(qos_, to_dds(*p.deadline));
    if (p.liveliness_lease) {
      dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, to_dds(*p.liveliness_lease));
    }
    if (!p.user_data.empty()) dds_qset_userdata(qos_, p.user_data.data(), p.user_data.size());
  }
  if (!p.partitions.empty()) {
    std::vector<const char*> names;
    names.reserve(p.partitions.size());
    for (const auto& name : p.partitions) names.push_back(name.c_str());
    dds_qset_partition(qos_, static_cast<uint32_t>(names.size()), names.data());
  }
}

void set_every_partition(dds_qos_t* qos) {
  const char* every[] = {"", "*"};
  dds_qset_partition(qos, 2, every);
}

}  // namespace armstack::dds
