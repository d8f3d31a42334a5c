#include "armstack/replay/replayer.hpp"

#include <sys/prctl.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <optional>
#include <regex>
#include <stdexcept>
#include <thread>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/replay/raw_writer.hpp"
#include "armstack/runtime/latency_histogram.hpp"

namespace armstack::replay {

using Clock = std::chrono::steady_clock;

Remap parse_remap(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos || colon == 0) {
    throw std::invalid_argument("remap '" + spec + "': expected FROM:TO");
  }
  return {spec.substr(0, colon), spec.substr(colon + 1)};
}

std::string apply_remaps(const std::vector<Remap>& remaps, const std::string& topic) {
  for (const Remap& r : remaps) {
    if (topic.compare(0, r.from.size(), r.from) == 0) return r.to + topic.substr(r.from.size());
  }
  return topic;
}

namespace {

// Bytes of a hex string in the channel metadata; empty when absent or not hex.
std::vector<uint8_t> from_hex(const log::StringMap& metadata, const std::string& key) {
  const auto it = metadata.find(key);
  if (it == metadata.end() || it->second.size() % 2 != 0) return {};
  const auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  std::vector<uint8_t> out(it->second.size() / 2);
  for (size_t i = 0; i < out.size(); ++i) {
    const int hi = digit(it->second[2 * i]), lo = digit(it->second[2 * i + 1]);
    if (hi < 0 || lo < 0) return {};
    out[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return out;
}
struct StopIteration {};  // unwinds the reader's message loop

// Reads the log's messages in log-time order on a thread of its own, a few
// chunks ahead of the one publishing them: loading a chunk (read,
// decompress, CRC, index) takes hundreds of microseconds for 1 MiB and
// would otherwise delay the message due next.
class ReadAhead {
 public:
  struct Message {
    uint16_t channel_id = 0;
    uint64_t log_time = 0;
    uint64_t publish_time = 0;
    std::vector<uint8_t> bytes;
  };
  using Selector = std::function<bool(const log::MessageView&)>;

  // Messages for which `selected` is true, up to the first after `end`
  // (log_time ns), at most `max_bytes` queued (one message always fits).
  ReadAhead(const log::McapReader& reader, Selector selected, uint64_t end, size_t max_bytes)
      : max_bytes_(max_bytes) {
    thread_ = std::thread([this, &reader, selected = std::move(selected), end] {
      try {
        reader.for_each_message_in_log_time_order([&](const log::MessageView& m) {
          if (stop_.load()) throw StopIteration{};
          if (m.log_time > end) throw StopIteration{};
          if (!selected(m)) return;
          Message out{m.channel_id, m.log_time, m.publish_time, {}};
          out.bytes.reserve(RawWriter::buffer_size(m.data.size()));
          const auto* p = reinterpret_cast<const uint8_t*>(m.data.data());
          out.bytes.assign(p, p + m.data.size());
          std::unique_lock lock(mutex_);
          room_.wait(lock, [&] {
            return stop_.load() || queue_.empty() || queued_bytes_ + cost(out) <= max_bytes_;
          });
          if (stop_.load()) throw StopIteration{};
          queued_bytes_ += cost(out);
          queue_.push_back(std::move(out));
          ready_.notify_one();
        });
      } catch (const StopIteration&) {
      } catch (...) {
        std::lock_guard lock(mutex_);
        error_ = std::current_exception();
      }
      std::lock_guard lock(mutex_);
      done_ = true;
      ready_.notify_one();
    });
  }
  ~ReadAhead() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    room_.notify_one();
    thread_.join();  // the reader checks stop_ at every message, selected or not
  }
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  // The next message; nullopt after the last. Rethrows the reader's error
  // (a corrupt chunk) once the messages before it are out.
  std::optional<Message> next() {
    std::unique_lock lock(mutex_);
    ready_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (queue_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return std::nullopt;
    }
    Message m = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= cost(m);
    room_.notify_one();
    return m;
  }

 private:
  // What a queued message holds in memory, so tiny messages are bounded too.
  static size_t cost(const Message& m) { return sizeof(Message) + m.bytes.capacity(); }

  const size_t max_bytes_;
  std::mutex mutex_;
  std::condition_variable ready_, room_;
  std::deque<Message> queue_;
  size_t queued_bytes_ = 0;
  std::atomic<bool> stop_{false};
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the rest exists
};

// Read-ahead budget: a few default (1 MiB) chunks' worth of messages.
constexpr size_t kReadAheadBytes = size_t{16} << 20;
}  // namespace

struct Replayer::Impl {
  ReplayOptions options;
  log::McapReader reader;
  std::unique_ptr<dds::Participant> participant;
  std::map<uint16_t, std::unique_ptr<RawWriter>> writers;
  std::vector<ChannelSummary> summaries;
  std::vector<std::string> skipped;
  std::vector<std::string> unmatched;  // topics without a reader when the replay began
  uint64_t window_start = 0;           // log_time ns, inclusive
  uint64_t window_end = 0;             // log_time ns, inclusive

  mutable std::mutex mutex;
  std::condition_variable cv;
  bool paused = false;
  bool step_requested = false;
  bool stop_requested = false;
  Clock::time_point t0;           // when the pass's first message (went) out
  Clock::time_point pause_start;  // while paused
  ReplayProgress progress;
  runtime::LatencyHistogram lateness;
  std::map<uint16_t, SkippedMessages> skipped_messages;  // by channel
  // For reports while the read-ahead thread owns the reader.
  std::map<uint16_t, std::string> topic_of;  // recorded topic by channel id
  uint64_t first_log_time = 0;

  explicit Impl(ReplayOptions o) : options(std::move(o)) {
    if (!(options.rate > 0) || !std::isfinite(options.rate)) {
      throw std::invalid_argument("rate must be a positive number");
    }
    reader.open(options.file);
    const std::regex include(options.include.empty() ? std::string(".*") : options.include,
                             std::regex::ECMAScript);
    const std::optional<std::regex> exclude =
        options.exclude.empty() ? std::nullopt
                                : std::optional<std::regex>(std::regex(options.exclude));

    const uint64_t first = reader.statistics().message_start_time;
    first_log_time = first;
    for (const auto& [id, channel] : reader.channels()) topic_of[id] = channel.topic;
    auto offset_ns = [&](double s) {
      if (s < 0) throw std::invalid_argument("start/end offsets must be >= 0");
      return first + static_cast<uint64_t>(std::llround(s * 1e9));
    };
    window_start = options.start_s ? offset_ns(*options.start_s) : first;
    window_end = options.end_s ? offset_ns(*options.end_s) : UINT64_MAX;
    if (window_end < window_start) throw std::invalid_argument("--end is before --start");

    // Channels to replay.
    struct Pending {
      const log::Channel* channel;
      std::string type_name;
      std::optional<KeyExtractor> key;
      std::optional<dds_data_representation_id_t> representation;
      uint64_t count = 0;
    };
    std::map<uint16_t, Pending> pending;
    for (const auto& entry : reader.channels()) {
      const uint16_t id = entry.first;
      const log::Channel& ch = entry.second;  // a plain reference: the lambda below captures it
      const std::string why = [&]() -> std::string {
        if (!std::regex_search(ch.topic, include)) return "not selected by --topics";
        if (exclude && std::regex_search(ch.topic, *exclude)) return "excluded by --exclude";
        if (ch.message_encoding != "cdr") return "message encoding '" + ch.message_encoding + "'";
        return {};
      }();
      if (!why.empty()) {
        skipped.push_back(ch.topic + ": " + why);
        continue;
      }
      Pending p{&ch, {}, std::nullopt, std::nullopt, 0};
      const log::Schema* schema = reader.schema(ch.schema_id);
      const auto tn = ch.metadata.find("dds.type_name");
      p.type_name = tn != ch.metadata.end() ? tn->second : schema ? schema->name : "";
      if (p.type_name.empty()) {
        skipped.push_back(ch.topic + ": no DDS type name (no schema, no dds.type_name)");
        continue;
      }
      if (keyed_from_metadata(ch.metadata)) {
        try {
          if (schema == nullptr || schema->encoding != "omgidl") {
            throw dyntype::Error("no omgidl schema to find the key fields in");
          }
          dyntype::ParseOptions po;
          po.top_level = schema->name;
          p.key.emplace(dyntype::parse_idl(schema->data_as_text(), po));
        } catch (const std::exception& e) {
          skipped.push_back(ch.topic + ": keyed, but " + e.what());
          continue;
        }
      }
      pending.emplace(id, std::move(p));
    }

    // One pass to count what will go out and see each channel's encoding.
    reader.for_each_message([&](const log::MessageView& m) {
      const auto it = pending.find(m.channel_id);
      if (it == pending.end() || m.log_time < window_start || m.log_time > window_end) return;
      ++it->second.count;
      if (!it->second.representation) it->second.representation = representation_of(m.data);
    });

    participant = std::make_unique<dds::Participant>([&] {
      dds::DomainOptions domain(options.domain, options.dds_config);
      domain.security = options.security;
      return domain;
    }());
    for (auto& [id, p] : pending) {
      if (p.count == 0) {
        skipped.push_back(p.channel->topic + ": no messages in the selected time window");
        continue;
      }
      RawWriterOptions wo;
      wo.topic = apply_remaps(options.remaps, p.channel->topic);
      wo.type_name = p.type_name;
      wo.qos = qos_from_metadata(p.channel->metadata);
      wo.key = p.key;
      wo.representation = p.representation.value_or(DDS_DATA_REPRESENTATION_XCDR1);
      wo.type_information = from_hex(p.channel->metadata, "dds.type_information");
      wo.type_mapping = from_hex(p.channel->metadata, "dds.type_mapping");
      if (wo.type_information.empty() || wo.type_mapping.empty()) {
        wo.type_information.clear();
        wo.type_mapping.clear();
      }
      dds::validate_topic_name(wo.topic);
      writers.emplace(id, std::make_unique<RawWriter>(participant->handle(), wo));
      summaries.push_back({p.channel->topic, wo.topic, p.type_name, p.count});
      progress.total += p.count;
    }
    const uint64_t end_time = std::min(window_end, reader.statistics().message_end_time);
    progress.duration_s = end_time > window_start ? double(end_time - window_start) * 1e-9 : 0.0;
    paused = options.start_paused;
    progress.paused = paused;
    pause_start = Clock::now();
  }

  void wait_for_readers() {
    const auto deadline = Clock::now() + options.wait_for_readers;
    for (;;) {
      bool all = true;
      for (const auto& [id, w] : writers) all = all && w->matched() > 0;
      if (all) {
        // Publication-matched means this side knows the reader; the reader
        // may not know this writer yet and would drop a volatile sample.
        // Discovery on loopback completes both ways within ~20 ms.
        std::unique_lock lock(mutex);
        cv.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop_requested; });
        return;
      }
      if (Clock::now() >= deadline) {
        for (const auto& [id, w] : writers) {
          if (w->matched() == 0) unmatched.push_back(w->topic());
        }
        return;
      }
      std::unique_lock lock(mutex);
      if (stop_requested) return;
      cv.wait_for(lock, std::chrono::milliseconds(2));
    }
  }

  // Throws StopIteration when stopped.
  void publish_pass() {
    bool first = true;
    uint64_t base = 0;
    ReadAhead ahead(
        reader,
        [this](const log::MessageView& m) {
          return m.log_time >= window_start && writers.contains(m.channel_id);
        },
        window_end, kReadAheadBytes);
    while (std::optional<ReadAhead::Message> m = ahead.next()) {
      double late_us = -1;  // how late it goes out; negative: not timed
      {
        std::unique_lock lock(mutex);
        const bool sets_clock = first;
        if (first) {
          first = false;
          base = m->log_time;
          t0 = Clock::now();
          if (paused) pause_start = t0;
        }
        const auto at = [&] {
          return t0 + std::chrono::nanoseconds(
                          static_cast<int64_t>(double(m->log_time - base) / options.rate));
        };
        for (;;) {
          if (stop_requested) throw StopIteration{};
          if (paused) {
            if (step_requested) {
              step_requested = false;
              // This message goes out now; the clock stays held from here.
              const auto now = Clock::now();
              t0 = now - (at() - t0);
              pause_start = now;
              break;
            }
            cv.wait(lock);
            continue;
          }
          const auto target = at();
          const auto now = Clock::now();
          if (now >= target) {
            if (!sets_clock) {
              late_us = std::chrono::duration<double, std::micro>(now - target).count();
            }
            break;
          }
          if (target - now > options.spin) {
            cv.wait_until(lock, target - options.spin);
            continue;
          }
          // The last stretch busy-waits: waking from a sleep is late by
          // tens of microseconds here, more under load. Unlocked, so a
          // pause or stop still gets in; the loop re-checks both.
          lock.unlock();
          while (Clock::now() < target) {
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#endif
          }
          lock.lock();
        }
      }
      try {
        writers.at(m->channel_id)
            ->write(std::move(m->bytes), static_cast<int64_t>(m->publish_time));
      } catch (const dyntype::Error& e) {  // the key: a DecodeError, or a field of another shape
        std::lock_guard lock(mutex);
        SkippedMessages& s = skipped_messages[m->channel_id];
        if (s.count++ == 0) {
          s.topic = topic_of.at(m->channel_id);
          s.first_at_s = double(m->log_time - first_log_time) * 1e-9;
          s.first_error = e.what();
        }
        continue;
      }
      std::lock_guard lock(mutex);
      if (late_us >= 0) lateness.add(late_us);  // counted once it went out
      ++progress.published;
      progress.position_s = double(m->log_time - window_start) * 1e-9;
    }
  }
};

Replayer::Replayer(ReplayOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Replayer::~Replayer() = default;

uint64_t Replayer::run() {
  Impl& d = *impl_;
  // Sleeps end on time, not up to the default 50 us timer slack later.
  const int slack = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  (void)prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0);
  struct RestoreSlack {
    int ns;
    ~RestoreSlack() {
      if (ns > 0) (void)prctl(PR_SET_TIMERSLACK, static_cast<unsigned long>(ns), 0, 0, 0);
    }
  } restore{slack};
  d.wait_for_readers();
  uint64_t total = 0;
  for (uint32_t pass = 1;; ++pass) {
    {
      std::lock_guard lock(d.mutex);
      d.progress.pass = pass;
      d.progress.published = 0;
      d.progress.position_s = 0;
    }
    try {
      d.publish_pass();
    } catch (const StopIteration&) {
    }
    std::lock_guard lock(d.mutex);
    total += d.progress.published;
    if (d.stop_requested || !d.options.loop || d.progress.published == 0) break;
  }
  for (const auto& [id, w] : d.writers) (void)w->wait_for_acks(d.options.drain);
  std::lock_guard lock(d.mutex);
  d.progress.finished = true;
  return total;
}

void Replayer::pause() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->paused) return;
  impl_->paused = true;
  impl_->progress.paused = true;
  impl_->pause_start = Clock::now();
  impl_->cv.notify_all();
}

void Replayer::resume() {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->paused) return;
  impl_->paused = false;
  impl_->progress.paused = false;
  impl_->t0 += Clock::now() - impl_->pause_start;  // the held time does not count
  impl_->cv.notify_all();
}

void Replayer::toggle_pause() {
  if (progress().paused) {
    resume();
  } else {
    pause();
  }
}

void Replayer::step() {
  std::lock_guard lock(impl_->mutex);
  if (!impl_->paused) return;
  impl_->step_requested = true;
  impl_->cv.notify_all();
}

void Replayer::stop() {
  std::lock_guard lock(impl_->mutex);
  impl_->stop_requested = true;
  impl_->cv.notify_all();
}

ReplayProgress Replayer::progress() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->progress;
}

ReplayTiming Replayer::timing() const {
  std::lock_guard lock(impl_->mutex);
  const runtime::LatencyHistogram& h = impl_->lateness;
  return {h.count(), h.percentile_us(0.5), h.percentile_us(0.99), h.max_us()};
}

std::vector<SkippedMessages> Replayer::undecodable() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<SkippedMessages> out;
  for (const auto& [id, s] : impl_->skipped_messages) out.push_back(s);
  return out;
}

const std::vector<ChannelSummary>& Replayer::channels() const {
  return impl_->summaries;
}
const std::vector<std::string>& Replayer::unmatched_at_start() const {
  return impl_->unmatched;
}

const std::vector<std::string>& Replayer::skipped() const {
  return impl_->skipped;
}

}  // namespace armstack::replay
