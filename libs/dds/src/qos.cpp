#include "armstack/dds/qos.hpp"

#include <stdexcept>

#include "armstack/dds/entity.hpp"

namespace armstack::dds {

using std::chrono::milliseconds;

const std::vector<QosProfile>& profiles() {
  static const std::vector<QosProfile> all = {
      {"command", Reliability::reliable, Durability::volatile_, 16, {}, {}},
      {"trajectory", Reliability::reliable, Durability::volatile_, 4, {}, {}},
      {"control", Reliability::reliable, Durability::volatile_, 1, milliseconds(20), {}},
      {"state", Reliability::reliable, Durability::volatile_, 1, milliseconds(20), {}},
      {"status", Reliability::reliable, Durability::transient_local, 64, {}, {}},
      {"health", Reliability::best_effort, Durability::volatile_, 1, {}, milliseconds(1000)},
      {"request", Reliability::reliable, Durability::volatile_, 16, {}, {}},
  };
  return all;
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

Qos::Qos(const QosProfile& p, EndpointKind kind) : qos_(dds_create_qos()) {
  dds_qset_reliability(qos_,
                       p.reliability == Reliability::reliable ? DDS_RELIABILITY_RELIABLE
                                                              : DDS_RELIABILITY_BEST_EFFORT,
                       to_dds(milliseconds(100)));
  dds_qset_durability(qos_, p.durability == Durability::transient_local
                                ? DDS_DURABILITY_TRANSIENT_LOCAL
                                : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, p.history_depth);
  // A reader requesting a deadline shorter than the writer offers gets no
  // data at all, so only writers carry the deadline; readers watch staleness
  // themselves from sample timestamps.
  if (p.deadline && kind == EndpointKind::writer) dds_qset_deadline(qos_, to_dds(*p.deadline));
  if (p.liveliness_lease) {
    dds_qset_liveliness(qos_, DDS_LIVELINESS_AUTOMATIC, to_dds(*p.liveliness_lease));
  }
}

}  // namespace armstack::dds
