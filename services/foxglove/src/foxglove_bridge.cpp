#include "armstack/services/foxglove_bridge.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <atomic>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "armstack/dds/qos.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "armstack/recording/endpoint.hpp"
#include "armstack/replay/raw_writer.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::services {

namespace topics = runtime::topics;
namespace ws = foxglove_ws;

namespace {

constexpr uint32_t kTakeBatch = 64;
constexpr int kTypeAttempts = 10;
// A reader keeps what a moment's delay of its listener needs, not more: a
// live view wants the newest samples and must never back-pressure a writer.
constexpr int32_t kReaderDepth = 100;

std::string participant_id(const dds_guid_t& guid) {
  return recording::guid_hex(guid).substr(0, 24);  // the GUID prefix
}

// What a client may publish: the leaf of <robot>/<leaf> and its type.
const dds_topic_descriptor_t* publishable(const std::string& topic) {
  const auto slash = topic.find('/');
  if (slash == std::string::npos || slash == 0 || topic.find('/', slash + 1) != std::string::npos) {
    return nullptr;
  }
  const std::string_view leaf = std::string_view(topic).substr(slash + 1);
  if (leaf == topics::kGoal) return &armstack_GoalPose_desc;
  if (leaf == topics::kProgram) return &armstack_Program_desc;
  if (leaf == topics::kCancel) return &armstack_CancelRequest_desc;
  return nullptr;
}

std::vector<uint8_t> bytes_of(const dds_topic_descriptor_t& d, bool information) {
  const auto& m = information ? d.type_information : d.type_mapping;
  return {m.data, m.data + m.sz};
}

}  // namespace

struct FoxgloveBridge::Impl {
  struct Channel {
    Impl* impl = nullptr;
    ws::ChannelId id = 0;
    std::string topic;
    std::string type_name;
    dds_entity_t topic_entity = 0;
    recording::WriterQos qos;
    dds_entity_t reader = 0;  // while subscribed; guarded by channels_mutex
  };

  struct PublishTarget {
    std::string type_name;
    std::unique_ptr<replay::RawWriter> writer;
    std::optional<dyntype::Codec> codec;
    dds_data_representation_id_t representation = DDS_DATA_REPRESENTATION_XCDR1;
    uint64_t seq = 0;
  };

  Impl(const dds::Participant& p, FoxgloveBridgeOptions o,
       std::function<void(int, const std::string&)> l)
      : participant(p),
        options(std::move(o)),
        log(std::move(l)),
        filter(options.topics, options.exclude) {}

  const dds::Participant& participant;
  FoxgloveBridgeOptions options;
  std::function<void(int, const std::string&)> log;
  recording::TopicFilter filter;
  std::string own_id;
  std::unique_ptr<ws::Server> server;

  mutable std::mutex channels_mutex;
  std::map<std::string, std::unique_ptr<Channel>> channels;  // by topic
  std::map<ws::ChannelId, Channel*> by_id;

  // Network thread only (the server's callbacks), and stop().
  std::map<std::string, PublishTarget> targets;

  dds_entity_t publications = 0;
  dds_entity_t subscriptions = 0;
  dds_entity_t waitset = 0;
  dds_entity_t guard = 0;
  std::thread discovery;
  std::atomic<bool> stopping{false};
  bool stopped = false;

  // ---- DDS to clients ------------------------------------------------------

  static void on_data(dds_entity_t reader, void* arg) {
    auto* c = static_cast<Channel*>(arg);
    c->impl->take(*c, reader);
  }

  void take(const Channel& c, dds_entity_t reader) {
    ddsi_serdata* data[kTakeBatch];
    dds_sample_info_t infos[kTakeBatch];
    for (;;) {
      const dds_return_t n = dds_takecdr(reader, data, kTakeBatch, infos, DDS_ANY_STATE);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          const uint32_t size = ddsi_serdata_size(data[i]);
          ddsrt_iovec_t iov{};
          ddsi_serdata* ref = ddsi_serdata_to_ser_ref(data[i], 0, size, &iov);
          server->send_message(
              c.id, static_cast<uint64_t>(std::max<int64_t>(0, infos[i].source_timestamp)),
              static_cast<const uint8_t*>(iov.iov_base), iov.iov_len);
          ddsi_serdata_to_ser_unref(ref, &iov);
        }
        ddsi_serdata_unref(data[i]);
      }
      if (static_cast<uint32_t>(n) < kTakeBatch) return;
    }
  }

  void start_reading(ws::ChannelId id) {
    std::lock_guard lock(channels_mutex);
    auto it = by_id.find(id);
    if (it == by_id.end() || it->second->reader > 0) return;
    Channel& c = *it->second;
    dds_qos_t* q = recording::reader_qos_for(c.qos);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, std::max(c.qos.depth, kReaderDepth));
    dds_listener_t* listener = dds_create_listener(&c);
    dds_lset_data_available(listener, &Impl::on_data);
    const dds_entity_t r = dds_create_reader(participant.handle(), c.topic_entity, q, listener);
    dds_delete_listener(listener);
    dds_delete_qos(q);
    if (r < 0) {
      log(2, "cannot read " + c.topic + ": " + dds_strretcode(r));
      return;
    }
    c.reader = r;
    // A transient-local writer of this process delivers its history inside
    // dds_create_reader, before the listener is armed.
    take(c, r);
  }

  void stop_reading(ws::ChannelId id) {
    std::lock_guard lock(channels_mutex);
    auto it = by_id.find(id);
    if (it == by_id.end() || it->second->reader <= 0) return;
    (void)dds_delete(it->second->reader);  // waits for a running listener
    it->second->reader = 0;
  }

  // ---- discovery -----------------------------------------------------------

  // One channel per topic with a live writer of a type that can be had.
  // Returns false, saying why in `error`, when a type lookup failed and
  // should be retried.
  bool add_channel(dds_builtintopic_endpoint_t& ep, std::string& error) {
    const std::string name = ep.topic_name;
    recording::DiscoveredType type;
    try {
      // The recorder leaves such topics out (a replay of a foreign type
      // must not take the compiled one); a live view shows what it can.
      type = recording::create_topic_for(participant.handle(), ep, options.type_lookup_timeout,
                                         /*compiled_fallback=*/true);
    } catch (const std::exception& e) {
      error = e.what();
      return false;
    }
    auto c = std::make_unique<Channel>();
    c->impl = this;
    c->topic = name;
    c->type_name = ep.type_name;
    c->topic_entity = type.topic;
    c->qos = recording::writer_qos_from(ep.qos);
    ws::ChannelInfo info{name, "cdr", c->type_name, dyntype::to_idl(type.library), "omgidl"};
    std::lock_guard lock(channels_mutex);
    c->id = server->add_channel(std::move(info));
    by_id[c->id] = c.get();
    channels[name] = std::move(c);
    return true;
  }

  void remove_channel(const std::string& name) {
    std::unique_ptr<Channel> c;
    {
      std::lock_guard lock(channels_mutex);
      auto it = channels.find(name);
      if (it == channels.end()) return;
      c = std::move(it->second);
      channels.erase(it);
      by_id.erase(c->id);
      if (c->reader > 0) (void)dds_delete(c->reader);
    }
    server->remove_channel(c->id);
    (void)dds_delete(c->topic_entity);
  }

  template <class Fn>
  static void read_alive(dds_entity_t reader, Fn&& fn) {
    // Instances that are gone first: they are taken, so they do not pile up.
    for (;;) {
      void* samples[16] = {};
      dds_sample_info_t infos[16];
      const dds_return_t n = dds_take_mask(reader, samples, infos, 16, 16,
                                           DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                               DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE |
                                               DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE);
      if (n <= 0) break;
      (void)dds_return_loan(reader, samples, n);
    }
    for (;;) {
      void* samples[64] = {};
      dds_sample_info_t infos[64];
      const dds_return_t n =
          dds_read_mask(reader, samples, infos, 64, 64,
                        DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          fn(*static_cast<dds_builtintopic_endpoint_t*>(samples[i]), infos[i].instance_handle);
        }
      }
      (void)dds_return_loan(reader, samples, n);
      if (n < 64) return;
    }
  }

  void discover() {
    // Writers whose type could not be had, attempts: another writer of the
    // topic may answer.
    std::map<dds_instance_handle_t, int> failed;
    while (!stopping) {
      (void)dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(200));
      if (stopping) break;
      ws::ConnectionGraph graph;
      std::map<std::string, std::string> labels;  // participant -> a name its writers give
      std::set<std::string> written;
      read_alive(publications, [&](dds_builtintopic_endpoint_t& ep, dds_instance_handle_t writer) {
        if (ep.topic_name == nullptr || ep.type_name == nullptr) return;
        const std::string pid = participant_id(ep.participant_key);
        if (pid == own_id) return;
        const std::string name = ep.topic_name;
        if (name.starts_with("DCPS")) return;
        void* data = nullptr;
        size_t size = 0;
        if (ep.qos != nullptr && dds_qget_userdata(ep.qos, &data, &size) && data != nullptr) {
          labels[pid].assign(static_cast<const char*>(data), size);
        }
        dds_free(data);
        graph.published[name].insert(pid);
        if (!filter.matches(name)) return;
        written.insert(name);
        bool known = false;
        {
          std::lock_guard lock(channels_mutex);
          known = channels.count(name) != 0;
        }
        auto f = failed.find(writer);
        if (known || (f != failed.end() && f->second >= kTypeAttempts)) return;
        std::string error;
        if (add_channel(ep, error)) {
          failed.erase(writer);
        } else if (++failed[writer] == kTypeAttempts) {
          log(1, "no channel for " + name + " (" + ep.type_name + ") from writer " +
                     recording::guid_hex(ep.key) + ": " + error);
        }
      });
      read_alive(subscriptions, [&](dds_builtintopic_endpoint_t& ep, dds_instance_handle_t) {
        if (ep.topic_name == nullptr) return;
        const std::string pid = participant_id(ep.participant_key);
        const std::string name = ep.topic_name;
        if (pid != own_id && !name.starts_with("DCPS")) graph.subscribed[name].insert(pid);
      });
      std::vector<std::string> gone;
      {
        std::lock_guard lock(channels_mutex);
        for (const auto& [name, c] : channels) {
          if (written.count(name) == 0) gone.push_back(name);
        }
      }
      for (const auto& name : gone) remove_channel(name);
      // A node's id: what its writers say it is (the stage's name), and its
      // participant, which is what is unique.
      auto relabel = [&](std::map<std::string, std::set<std::string>>& m) {
        for (auto& [topic, ids] : m) {
          std::set<std::string> named;
          for (const auto& id : ids) {
            auto l = labels.find(id);
            named.insert(l != labels.end() && !l->second.empty() ? l->second + " " + id : id);
          }
          ids = std::move(named);
        }
      };
      relabel(graph.published);
      relabel(graph.subscribed);
      server->set_graph(std::move(graph));
    }
  }

  // ---- clients to DDS ------------------------------------------------------

  std::string client_advertise(const ws::ClientChannel& c) {
    const dds_topic_descriptor_t* desc = publishable(c.topic);
    if (desc == nullptr) {
      return "clients may publish goals, programs and cancels only (<robot>/goal, "
             "<robot>/program, <robot>/cancel)";
    }
    if (!c.schema_name.empty() && c.schema_name != desc->m_typename) {
      return "its type is " + std::string(desc->m_typename) + ", not " + c.schema_name;
    }
    if (targets.count(c.topic) != 0) return {};
    PublishTarget t;
    t.type_name = desc->m_typename;
    try {
      // The type's model, from a topic of the compiled type (deleted again:
      // the raw writer has its own).
      const dds_entity_t topic =
          dds_create_topic(participant.handle(), desc, c.topic.c_str(), nullptr, nullptr);
      if (topic < 0) return std::string("cannot create the topic: ") + dds_strretcode(topic);
      try {
        t.codec.emplace(dyntype::library_from_entity(topic));
      } catch (...) {
        (void)dds_delete(topic);
        throw;
      }
      (void)dds_delete(topic);
      t.representation = t.codec->library().top().extensibility == dyntype::Extensibility::final_
                             ? DDS_DATA_REPRESENTATION_XCDR1
                             : DDS_DATA_REPRESENTATION_XCDR2;
      replay::RawWriterOptions ro;
      ro.topic = c.topic;
      ro.type_name = t.type_name;
      ro.qos = dds::profile("command");
      ro.representation = t.representation;
      ro.type_information = bytes_of(*desc, true);
      ro.type_mapping = bytes_of(*desc, false);
      t.writer = std::make_unique<replay::RawWriter>(participant.handle(), std::move(ro));
    } catch (const std::exception& e) {
      return std::string("cannot write it here: ") + e.what();
    }
    log(0, "client " + std::to_string(c.client) + " publishes on " + c.topic + " (" + c.encoding +
               ")");
    targets.emplace(c.topic, std::move(t));
    return {};
  }

  std::string client_message(const ws::ClientChannel& c, const uint8_t* data, size_t size) {
    auto it = targets.find(c.topic);
    if (it == targets.end()) return "the topic is not open for publishing";
    PublishTarget& t = it->second;
    std::vector<uint8_t> bytes;
    const int64_t now = dds_time();
    try {
      if (c.encoding == "json") {
        nlohmann::ordered_json j = nlohmann::ordered_json::parse(data, data + size);
        if (!j.is_object()) return "JSON of a " + t.type_name + " must be an object";
        // The writer stamps what it writes, as every armstack writer does.
        nlohmann::ordered_json stamped;
        stamped["stamp"] = {{"source_time_ns", now}, {"seq", ++t.seq}};
        for (auto& [key, value] : j.items()) {
          if (key != "stamp") stamped[key] = std::move(value);
        }
        dyntype::EncodeOptions eo;
        eo.version = t.representation == DDS_DATA_REPRESENTATION_XCDR1
                         ? dyntype::XcdrVersion::xcdr1
                         : dyntype::XcdrVersion::xcdr2;
        bytes = t.codec->encode(stamped, eo);
      } else {
        bytes.assign(data, data + size);
        const std::span<const std::byte> sample(reinterpret_cast<const std::byte*>(bytes.data()),
                                                bytes.size());
        if (bytes.size() < 4 || replay::representation_of(sample) != t.representation) {
          return std::string("a ") + t.type_name + " travels as " +
                 (t.representation == DDS_DATA_REPRESENTATION_XCDR1
                      ? "XCDR1 (encapsulation 00 01 or 00 00)"
                      : "XCDR2") +
                 ", with its 4-byte encapsulation header";
        }
        // Strictly decoded before it reaches DDS: a malformed goal is
        // refused here with its offset and field, not in the planner.
        (void)t.codec->to_json(std::span<const uint8_t>(bytes));
      }
    } catch (const nlohmann::json::exception& e) {
      return std::string("not JSON: ") + e.what();
    } catch (const dyntype::Error& e) {
      return "not a valid " + t.type_name + ": " + e.what();
    }
    try {
      t.writer->write(std::move(bytes), now);
    } catch (const std::exception& e) {
      return e.what();
    }
    return {};
  }
};

FoxgloveBridge::FoxgloveBridge(const dds::Participant& participant, FoxgloveBridgeOptions options,
                               std::function<void(int, const std::string&)> log)
    : impl_(std::make_unique<Impl>(participant, std::move(options), std::move(log))) {
  Impl& m = *impl_;
  dds_guid_t guid{};
  if (dds_get_guid(participant.handle(), &guid) == DDS_RETCODE_OK) m.own_id = participant_id(guid);
  ws::ServerOptions so;
  so.address = m.options.address;
  so.port = m.options.port;
  so.client_queue_bytes = m.options.client_queue_bytes;
  if (m.options.client_publish) so.client_encodings = {"cdr", "json"};
  so.metadata = {{"dds.domain", std::to_string(participant.domain_id())}};
  ws::ServerCallbacks cb;
  cb.on_first_subscriber = [&m](ws::ChannelId id) { m.start_reading(id); };
  cb.on_last_unsubscribed = [&m](ws::ChannelId id) { m.stop_reading(id); };
  cb.on_client_advertise = [&m](const ws::ClientChannel& c) { return m.client_advertise(c); };
  cb.on_client_message = [&m](const ws::ClientChannel& c, const uint8_t* d, size_t n) {
    return m.client_message(c, d, n);
  };
  cb.log = m.log;
  m.server = std::make_unique<ws::Server>(so, cb);
  const dds_entity_t pp = participant.handle();
  m.publications = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  m.subscriptions = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  m.waitset = dds_create_waitset(pp);
  m.guard = dds_create_guardcondition(pp);
  if (m.publications < 0 || m.subscriptions < 0 || m.waitset < 0 || m.guard < 0) {
    m.server->stop();
    throw std::runtime_error("foxglove bridge: cannot read DDS discovery");
  }
  (void)dds_set_status_mask(m.publications, DDS_DATA_AVAILABLE_STATUS);
  (void)dds_set_status_mask(m.subscriptions, DDS_DATA_AVAILABLE_STATUS);
  (void)dds_waitset_attach(m.waitset, m.publications, 0);
  (void)dds_waitset_attach(m.waitset, m.subscriptions, 0);
  (void)dds_waitset_attach(m.waitset, m.guard, 1);
  m.discovery = std::thread([&m] { m.discover(); });
}

FoxgloveBridge::~FoxgloveBridge() {
  stop();
}

uint16_t FoxgloveBridge::port() const {
  return impl_->server->port();
}

std::string FoxgloveBridge::url() const {
  const std::string& a = impl_->options.address;
  const std::string host = a.find(':') != std::string::npos ? "[" + a + "]" : a;
  return "ws://" + host + ":" + std::to_string(port());
}

ws::ServerStats FoxgloveBridge::stats() const {
  return impl_->server->stats();
}

std::vector<std::string> FoxgloveBridge::topics() const {
  std::lock_guard lock(impl_->channels_mutex);
  std::vector<std::string> out;
  for (const auto& [name, c] : impl_->channels) out.push_back(name);
  return out;
}

std::string FoxgloveBridge::summary() const {
  const auto s = stats();
  const uint64_t dropped = s.dropped;
  return url() + ": " + std::to_string(s.clients) + (s.clients == 1 ? " client, " : " clients, ") +
         std::to_string(s.channels.size()) + " channels, " + std::to_string(dropped) +
         " messages dropped for slow clients";
}

void FoxgloveBridge::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  m.stopped = true;
  m.stopping = true;
  (void)dds_set_guardcondition(m.guard, true);
  if (m.discovery.joinable()) m.discovery.join();
  // The network thread ends first: no callback runs while readers and
  // writers go.
  m.server->stop();
  {
    std::lock_guard lock(m.channels_mutex);
    for (auto& [name, c] : m.channels) {
      if (c->reader > 0) (void)dds_delete(c->reader);
      (void)dds_delete(c->topic_entity);
    }
    m.channels.clear();
    m.by_id.clear();
  }
  m.targets.clear();
  (void)dds_delete(m.publications);
  (void)dds_delete(m.subscriptions);
  (void)dds_delete(m.waitset);
  (void)dds_delete(m.guard);
}

Foxglove::Foxglove(const runtime::ServiceContext& context, FoxgloveBridgeOptions options)
    : participant_(context.participant), log_(context.log), options_(std::move(options)) {}

void Foxglove::run(const runtime::StopSource& stop) {
  auto log = log_;
  FoxgloveBridge bridge(participant_, options_, [log](int level, const std::string& text) {
    log->log(
        level == 0 ? spdlog::level::info : (level == 1 ? spdlog::level::warn : spdlog::level::err),
        text);
  });
  log_->info("serving {} (Foxglove: Open connection, Foxglove WebSocket)", bridge.url());
  while (!stop.wait_for(std::chrono::milliseconds(100))) {
    health_.set(runtime::ServiceState::ready, bridge.summary());
  }
  health_.set(runtime::ServiceState::stopping, "closing connections");
  bridge.stop();
}

}  // namespace armstack::services
