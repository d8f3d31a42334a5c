#include "armstack/recording/loss.hpp"

#include <sstream>

namespace armstack::recording {

void SeqTracker::observe(uint64_t seq, uint64_t log_time) {
  if (received_ == 0) {
    first_ = highest_ = seq;
  } else if (seq > highest_) {
    if (seq > highest_ + 1 && gaps_.size() < kMaxGaps) {
      gaps_.push_back({highest_ + 1, seq - 1, log_time});
    }
    highest_ = seq;
  } else {
    // Late (or before the first one seen, e.g. history of another instance).
    ++late_;
    if (seq < first_) first_ = seq;
  }
  ++received_;
}

uint64_t SeqTracker::lost() const {
  if (received_ == 0) return 0;
  const uint64_t span = highest_ - first_ + 1;
  return span > received_ ? span - received_ : 0;
}

uint64_t LossReport::lost() const {
  uint64_t n = 0;
  for (const auto& t : topics) n += t.lost;
  return n;
}
uint64_t LossReport::queue_dropped() const {
  uint64_t n = 0;
  for (const auto& t : topics) n += t.queue_dropped;
  return n;
}
uint64_t LossReport::disk_errors() const {
  uint64_t n = 0;
  for (const auto& t : topics) n += t.disk_errors;
  return n;
}

log::StringMap LossReport::to_metadata() const {
  log::StringMap m;
  m["total.lost"] = std::to_string(lost());
  m["total.queue_dropped"] = std::to_string(queue_dropped());
  m["total.disk_errors"] = std::to_string(disk_errors());
  for (const auto& t : topics) {
    const std::string p = "topic." + t.topic + ".";
    m[p + "received"] = std::to_string(t.received);
    m[p + "written"] = std::to_string(t.written);
    m[p + "lost"] = std::to_string(t.lost);
    m[p + "queue_dropped"] = std::to_string(t.queue_dropped);
    m[p + "disk_errors"] = std::to_string(t.disk_errors);
    m[p + "seq_checked"] = t.has_seq ? "true" : "false";
    for (const auto& w : t.writers) {
      std::ostringstream v;
      v << "received=" << w.received << " lost=" << w.lost << " seq=" << w.first_seq << ".."
        << w.last_seq;
      if (!w.gaps.empty()) {
        v << " gaps=";
        for (size_t i = 0; i < w.gaps.size(); ++i) {
          v << (i ? ";" : "") << w.gaps[i].first << "-" << w.gaps[i].last << "@"
            << w.gaps[i].log_time;
        }
      }
      m["writer." + t.topic + "." + w.writer] = v.str();
    }
  }
  return m;
}

std::string LossReport::one_line() const {
  uint64_t received = 0;
  for (const auto& t : topics) received += t.received;
  std::ostringstream s;
  s << "lost " << lost() << ", queue drops " << queue_dropped() << ", disk errors " << disk_errors()
    << " (" << topics.size() << " topics, " << received << " samples)";
  return s.str();
}

std::string LossReport::describe() const {
  std::ostringstream s;
  s << one_line() << "\n";
  for (const auto& t : topics) {
    if (t.lost + t.queue_dropped + t.disk_errors == 0) continue;
    s << "  " << t.topic << ": received " << t.received << ", lost " << t.lost << ", queue drops "
      << t.queue_dropped << ", disk errors " << t.disk_errors << "\n";
    for (const auto& w : t.writers) {
      if (w.lost == 0) continue;
      s << "    writer " << w.writer << ": lost " << w.lost << " of seq " << w.first_seq << ".."
        << w.last_seq;
      if (!w.gaps.empty()) s << ", first gap " << w.gaps[0].first << "-" << w.gaps[0].last;
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace armstack::recording
