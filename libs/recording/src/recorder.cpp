#include "armstack/recording/recorder.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "armstack/log/error.hpp"
#include "armstack/recording/endpoint.hpp"

namespace armstack::recording {

namespace {
constexpr uint32_t kTakeBatch = 64;

std::string iso_time_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

struct Recorder::Impl {
  struct Topic {
    Impl* impl = nullptr;
    size_t index = 0;
    std::string name;
    std::string type_name;
    std::string idl;
    log::StringMap metadata;
    std::optional<StampLayout> stamp;
    dds_entity_t topic = 0;
    dds_entity_t reader = 0;
    uint32_t sequence = 0;         // writer thread only
    uint64_t written_pending = 0;  // writer thread only: written, not yet in `written`
    // Guarded by stats_mutex.
    uint64_t received = 0;
    uint64_t written = 0;
    uint64_t queue_dropped = 0;
    uint64_t disk_errors = 0;
    std::map<dds_instance_handle_t, SeqTracker> writers;
  };

  struct Item {
    Topic* topic;
    size_t offset;  // of the sample's bytes in the queue's arena
    uint64_t log_time;
    uint64_t publish_time;
    uint32_t size;
  };

  Impl(const dds::Participant& p, RecorderOptions o)
      : participant(p), options(std::move(o)), filter(options.include, options.exclude) {}

  const dds::Participant& participant;
  RecorderOptions options;
  TopicFilter filter;

  dds_entity_t builtin_reader = 0;
  dds_entity_t waitset = 0;
  dds_entity_t guard = 0;
  std::thread discovery_thread;
  std::thread writer_thread;
  std::atomic<bool> stopping{false};
  std::atomic<bool> writer_done{false};
  bool stopped = false;
  std::mutex stop_mutex;

  // Topics: created by discovery, read by everyone; never removed before stop.
  mutable std::mutex topics_mutex;
  std::vector<std::unique_ptr<Topic>> topics;
  std::map<std::string, Topic*> by_name;

  mutable std::mutex stats_mutex;
  std::map<dds_instance_handle_t, std::string> writer_names;  // publication handle -> GUID

  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::vector<Item> queue;
  // The queued samples' bytes, copied in the listener while they are in its
  // cache; Cyclone's sample is released there and then, by the thread that
  // allocated it.
  std::vector<uint8_t> arena;
  uint64_t queued_bytes = 0;
  // The writer thread takes the queue every kWriterPoll, or sooner once it
  // is large: waking it for every batch a listener takes cost more context
  // switches than writing (64 B samples arrive at ~250 kHz).
  static constexpr auto kWriterPoll = std::chrono::milliseconds(5);
  static constexpr size_t kWakeSamples = 256;
  static constexpr uint64_t kWakeBytes = uint64_t{1} << 20;
  bool queue_is_large() const { return queue.size() >= kWakeSamples || queued_bytes >= kWakeBytes; }

  // Writer thread state (files guarded by files_mutex for files()).
  mutable std::mutex files_mutex;
  std::vector<std::string> file_names;
  unsigned next_split_index = 1;
  log::McapWriter writer;
  bool writer_failed = false;
  std::vector<uint16_t> channel_ids;  // per topic index, in the current file; 0 = not yet
  std::atomic<uint64_t> bytes_before_current{0};
  std::atomic<uint64_t> bytes_current{0};
  uint64_t start_time_ns = 0;

  // ---- files --------------------------------------------------------------

  std::string next_file_name() {
    const bool split = options.split_size_bytes > 0 || options.split_duration.count() > 0;
    std::lock_guard lock(files_mutex);
    if (!split) {
      if (!options.overwrite && std::filesystem::exists(options.output)) {
        throw log::LogError(
            log::ErrorKind::usage,
            options.output + " exists: choose another name (or allow replacing it)");
      }
      return options.output;
    }
    // Numbered on from the last file written, past any that exist (a
    // restarted recorder continues the series instead of replacing it).
    unsigned index = next_split_index;
    while (!options.overwrite && std::filesystem::exists(split_file_name(options.output, index))) {
      ++index;
    }
    next_split_index = index + 1;
    return split_file_name(options.output, index);
  }

  void open_file() {
    const std::string name = next_file_name();
    writer.open(name, options.writer);
    {
      std::lock_guard lock(files_mutex);
      file_names.push_back(name);
    }
    channel_ids.assign(channel_ids.size(), 0);
    log::StringMap info = options.info;
    info["version"] = log::default_library();
    info["start_time"] = iso_time_now();
    info["start_time_ns"] = std::to_string(start_time_ns);
    info["file_index"] = std::to_string(file_names.size());
    writer.write_metadata("armstack", info);
  }

  void close_file() {
    if (!writer.is_open()) return;
    try {
      if (!writer_failed) writer.write_metadata("losses", report().to_metadata());
      writer.close();
    } catch (const log::LogError&) {
      writer_failed = true;
      writer.close();
    }
    bytes_before_current += bytes_current.exchange(0);
  }

  uint16_t channel_for(Topic& t) {
    if (channel_ids.size() <= t.index) channel_ids.resize(t.index + 1, 0);
    uint16_t& id = channel_ids[t.index];
    if (id == 0) {
      const uint16_t schema = writer.add_schema(t.type_name, "omgidl", t.idl);
      id = writer.add_channel(schema, t.name, "cdr", t.metadata);
    }
    return id;
  }

  // Every recorded topic gets its channel in every file, even before (or
  // without) its first message, so a replay knows the topic exists.
  void register_new_channels() {
    if (writer_failed || !writer.is_open()) return;
    std::vector<Topic*> pending;
    {
      std::lock_guard lock(topics_mutex);
      for (const auto& t : topics) {
        if (t->index >= channel_ids.size() || channel_ids[t->index] == 0)
          pending.push_back(t.get());
      }
    }
    try {
      for (Topic* t : pending) (void)channel_for(*t);
    } catch (const log::LogError&) {
      writer_failed = true;
    }
  }

  void write_loop() {
    // Disk work yields to the receive path: a late write only grows the
    // queue, a late receive can lose best-effort samples. Nice 5, not more,
    // still gives it a quarter of a contended core.
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 5);
    std::vector<Item> batch;
    std::vector<uint8_t> bytes;
    auto opened = std::chrono::steady_clock::now();
    auto flushed = opened;
    for (;;) {
      {
        std::unique_lock lock(queue_mutex);
        queue_cv.wait_for(lock, kWriterPoll, [&] { return queue_is_large() || stopping.load(); });
        batch.swap(queue);
        bytes.swap(arena);
        arena.clear();
        queued_bytes = 0;
      }
      for (const Item& item : batch) {
        bool ok = false;
        if (!writer_failed) {
          try {
            writer.write_message(channel_for(*item.topic), ++item.topic->sequence, item.log_time,
                                 item.publish_time,
                                 std::span<const uint8_t>(bytes.data() + item.offset, item.size));
            ok = true;
          } catch (const log::LogError&) {
            writer_failed = true;
          }
        }
        if (ok) {
          ++item.topic->written_pending;
        } else {
          std::lock_guard lock(stats_mutex);
          ++item.topic->disk_errors;
        }
      }
      if (!batch.empty()) {
        // One lock per batch, not per message.
        std::lock_guard lock(stats_mutex);
        for (const Item& item : batch) {
          item.topic->written += item.topic->written_pending;
          item.topic->written_pending = 0;
        }
      }
      const bool drained = batch.empty();
      batch.clear();
      register_new_channels();
      if (!writer_failed && writer.is_open()) bytes_current = writer.stats().bytes_written;
      const auto now = std::chrono::steady_clock::now();
      if (!writer_failed && now - flushed >= options.flush_interval) {
        try {
          writer.flush_chunk();
        } catch (const log::LogError&) {
          writer_failed = true;
        }
        flushed = now;
      }
      const bool split_size =
          options.split_size_bytes > 0 && bytes_current >= options.split_size_bytes;
      const bool split_time =
          options.split_duration.count() > 0 && now - opened >= options.split_duration;
      if (!writer_failed && (split_size || split_time) && !stopping) {
        close_file();
        try {
          open_file();
        } catch (const log::LogError&) {
          writer_failed = true;
        }
        opened = flushed = now;
      }
      if (stopping && drained && writer_done) break;
    }
    close_file();
  }

  // ---- taking -------------------------------------------------------------

  static void on_data(dds_entity_t reader, void* arg) {
    auto* t = static_cast<Topic*>(arg);
    t->impl->take(*t, reader);
  }

  void take(Topic& t, dds_entity_t reader) {
    ddsi_serdata* data[kTakeBatch];
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_takecdr(reader, data, kTakeBatch, infos, DDS_ANY_STATE);
      if (n <= 0) return;
      const uint64_t now = static_cast<uint64_t>(dds_time());
      Item items[kTakeBatch];
      ddsi_serdata* serdata[kTakeBatch];
      uint32_t count = 0;
      {
        std::lock_guard lock(stats_mutex);
        for (dds_return_t i = 0; i < n; ++i) {
          if (!infos[i].valid_data) {
            ddsi_serdata_unref(data[i]);
            continue;
          }
          const uint32_t size = ddsi_serdata_size(data[i]);
          if (t.stamp) {
            uint8_t prefix[kSeqPrefixBytes];
            const size_t len = std::min<size_t>(size, sizeof prefix);
            ddsi_serdata_to_ser(data[i], 0, len, prefix);
            if (auto seq = read_seq({prefix, len}, *t.stamp)) {
              t.writers[infos[i].publication_handle].observe(*seq, now);
            }
          }
          ++t.received;
          serdata[count] = data[i];
          items[count++] =
              Item{&t, 0, now,
                   static_cast<uint64_t>(std::max<int64_t>(0, infos[i].source_timestamp)), size};
        }
      }
      uint64_t dropped = 0;
      bool wake = false;
      {
        std::lock_guard lock(queue_mutex);
        const bool was_large = queue_is_large();
        for (uint32_t i = 0; i < count; ++i) {
          if (queue.size() >= options.queue_max_samples ||
              queued_bytes + items[i].size > options.queue_max_bytes) {
            ++dropped;
            continue;
          }
          items[i].offset = arena.size();
          // By reference, then one copy (a resize would zero-fill first).
          ddsrt_iovec_t iov{};
          ddsi_serdata* ref = ddsi_serdata_to_ser_ref(serdata[i], 0, items[i].size, &iov);
          const auto* p = static_cast<const uint8_t*>(iov.iov_base);
          arena.insert(arena.end(), p, p + iov.iov_len);
          ddsi_serdata_to_ser_unref(ref, &iov);
          queued_bytes += items[i].size;
          queue.push_back(items[i]);
        }
        wake = !was_large && queue_is_large();
      }
      for (uint32_t i = 0; i < count; ++i) ddsi_serdata_unref(serdata[i]);
      if (wake) queue_cv.notify_one();
      if (dropped > 0) {
        std::lock_guard lock(stats_mutex);
        t.queue_dropped += dropped;
      }
      if (static_cast<uint32_t>(n) < kTakeBatch) return;
    }
  }

  // ---- discovery ----------------------------------------------------------

  void discover() {
    std::map<dds_instance_handle_t, int> retry;  // writers whose topic failed, attempts
    while (!stopping) {
      dds_attach_t triggered = 0;
      (void)dds_waitset_wait(waitset, &triggered, 1, DDS_MSECS(200));
      if (stopping) break;
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      // read, not take: a writer whose type could not be had stays there for a retry.
      for (;;) {
        const dds_return_t n =
            dds_read_mask(builtin_reader, samples, infos, 16, 16,
                          DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
        if (n <= 0) break;
        for (dds_return_t i = 0; i < n; ++i) {
          if (!infos[i].valid_data) continue;
          auto* ep = static_cast<dds_builtintopic_endpoint_t*>(samples[i]);
          {
            std::lock_guard lock(stats_mutex);
            writer_names[infos[i].instance_handle] = guid_hex(ep->key);
          }
          if (!consider(*ep)) retry[infos[i].instance_handle] = 0;
        }
        (void)dds_return_loan(builtin_reader, samples, n);
        if (n < 16) break;
      }
      for (auto it = retry.begin(); it != retry.end() && !stopping;) {
        bool done = true;
        const dds_return_t n = dds_read_instance(builtin_reader, samples, infos, 1, 1, it->first);
        if (n > 0) {
          if (infos[0].valid_data) {
            done = consider(*static_cast<dds_builtintopic_endpoint_t*>(samples[0])) ||
                   ++it->second >= 10;
          }
          (void)dds_return_loan(builtin_reader, samples, n);
        }
        it = done ? retry.erase(it) : std::next(it);
      }
    }
  }

  // A discovered writer: start recording its topic unless done or filtered.
  // Returns false when the topic should be retried (type not available yet).
  bool consider(dds_builtintopic_endpoint_t& ep) {
    if (ep.topic_name == nullptr || ep.type_name == nullptr) return true;
    const std::string name = ep.topic_name;
    if (name.starts_with("DCPS") || !filter.matches(name)) return true;
    {
      std::lock_guard lock(topics_mutex);
      if (by_name.contains(name)) return true;
    }
    try {
      start_topic(ep, name);
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }

  void start_topic(dds_builtintopic_endpoint_t& ep, const std::string& name) {
    DiscoveredType type = create_topic_for(participant.handle(), ep, options.type_lookup_timeout);
    const dds_entity_t pp = participant.handle();
    const dds_entity_t topic = type.topic;
    const dyntype::TypeLibrary& library = type.library;
    auto t = std::make_unique<Topic>();
    t->impl = this;
    t->name = name;
    t->type_name = ep.type_name;
    t->topic = topic;
    t->stamp = stamp_layout(library);
    const WriterQos wq = writer_qos_from(ep.qos);
    t->metadata = channel_metadata(t->type_name, wq, is_keyed(library));
    if (!type.type_information.empty() && !type.type_mapping.empty()) {
      t->metadata["dds.type_information"] = type.type_information;
      t->metadata["dds.type_mapping"] = type.type_mapping;
    }
    t->idl = dyntype::to_idl(library);
    Topic* raw = t.get();
    {
      std::lock_guard lock(topics_mutex);
      t->index = topics.size();
      topics.push_back(std::move(t));
      by_name[name] = raw;
    }
    dds_qos_t* rq = reader_qos_for(wq);
    dds_listener_t* listener = dds_create_listener(raw);
    dds_lset_data_available(listener, &Impl::on_data);
    raw->reader = dds_create_reader(pp, topic, rq, listener);
    dds_delete_listener(listener);
    try {
      dds::check_endpoint(raw->reader, pp, dds::EndpointRole::reader, name, rq);
    } catch (...) {
      dds_delete_qos(rq);
      throw;
    }
    dds_delete_qos(rq);
    // A local transient-local writer delivers its history inside
    // dds_create_reader, before the listener is armed: take it here.
    take(*raw, raw->reader);
    if (options.on_topic) options.on_topic(name, raw->type_name);
  }

  // ---- reports ------------------------------------------------------------

  LossReport report() const {
    LossReport r;
    std::lock_guard tl(topics_mutex);
    std::lock_guard sl(stats_mutex);
    for (const auto& t : topics) {
      TopicLoss tl2;
      tl2.topic = t->name;
      tl2.received = t->received;
      tl2.written = t->written;
      tl2.queue_dropped = t->queue_dropped;
      tl2.disk_errors = t->disk_errors;
      tl2.has_seq = t->stamp.has_value();
      for (const auto& [handle, tracker] : t->writers) {
        WriterLoss w;
        auto it = writer_names.find(handle);
        w.writer = it != writer_names.end() ? it->second : "handle:" + std::to_string(handle);
        w.received = tracker.received();
        w.lost = tracker.lost();
        w.first_seq = tracker.first();
        w.last_seq = tracker.highest();
        w.gaps = tracker.gaps();
        tl2.lost += w.lost;
        tl2.writers.push_back(std::move(w));
      }
      r.topics.push_back(std::move(tl2));
    }
    std::sort(r.topics.begin(), r.topics.end(),
              [](const TopicLoss& a, const TopicLoss& b) { return a.topic < b.topic; });
    return r;
  }
};

Recorder::Recorder(const dds::Participant& participant, RecorderOptions options)
    : impl_(std::make_unique<Impl>(participant, std::move(options))) {
  Impl& m = *impl_;
  m.start_time_ns = static_cast<uint64_t>(dds_time());
  m.open_file();  // throws before any thread exists
  const dds_entity_t pp = participant.handle();
  m.builtin_reader = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  m.waitset = dds_create_waitset(pp);
  if (m.builtin_reader < 0 || m.waitset < 0) {
    m.writer.close();
    throw std::runtime_error("cannot create the DCPSPublication reader");
  }
  (void)dds_set_status_mask(m.builtin_reader, DDS_DATA_AVAILABLE_STATUS);
  (void)dds_waitset_attach(m.waitset, m.builtin_reader, 0);
  m.guard = dds_create_guardcondition(pp);
  (void)dds_waitset_attach(m.waitset, m.guard, 1);
  m.writer_thread = std::thread([&m] { m.write_loop(); });
  m.discovery_thread = std::thread([&m] { m.discover(); });
}

Recorder::~Recorder() {
  stop();
}

void Recorder::stop() {
  Impl& m = *impl_;
  std::lock_guard lock(m.stop_mutex);
  if (m.stopped) return;
  m.stopped = true;
  m.stopping = true;
  (void)dds_set_guardcondition(m.guard, true);
  if (m.discovery_thread.joinable()) m.discovery_thread.join();
  // Deleting a reader waits for its listener; afterwards nothing is queued.
  {
    std::lock_guard tl(m.topics_mutex);
    for (auto& t : m.topics) {
      if (t->reader > 0) (void)dds_delete(t->reader);
      t->reader = 0;
      if (t->topic > 0) (void)dds_delete(t->topic);
      t->topic = 0;
    }
  }
  (void)dds_delete(m.builtin_reader);
  (void)dds_delete(m.waitset);
  (void)dds_delete(m.guard);
  m.writer_done = true;
  m.queue_cv.notify_one();
  if (m.writer_thread.joinable()) m.writer_thread.join();
}

RecorderStats Recorder::stats() const {
  const Impl& m = *impl_;
  RecorderStats s;
  const LossReport r = m.report();
  for (const auto& t : r.topics) {
    s.received += t.received;
    s.written += t.written;
  }
  s.topics = r.topics.size();
  s.lost = r.lost();
  s.queue_dropped = r.queue_dropped();
  s.disk_errors = r.disk_errors();
  s.bytes_written = m.bytes_before_current + m.bytes_current;
  {
    std::lock_guard lock(m.files_mutex);
    s.files = m.file_names.size();
    if (!m.file_names.empty()) s.current_file = m.file_names.back();
  }
  s.queued = s.received - s.written - s.queue_dropped - s.disk_errors;
  return s;
}

LossReport Recorder::losses() const {
  return impl_->report();
}

std::vector<std::string> Recorder::files() const {
  std::lock_guard lock(impl_->files_mutex);
  return impl_->file_names;
}

std::vector<std::string> Recorder::topics() const {
  std::lock_guard lock(impl_->topics_mutex);
  std::vector<std::string> names;
  for (const auto& [name, t] : impl_->by_name) names.push_back(name);
  return names;
}

}  // namespace armstack::recording
