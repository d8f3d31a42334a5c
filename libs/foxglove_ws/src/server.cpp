// Compiled as C++17 (see CMakeLists.txt): websocketpp 0.8 does not compile
// as C++20.
#include "armstack/foxglove_ws/server.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <vector>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace armstack::foxglove_ws {

namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
using Json = nlohmann::json;
using Message = websocketpp::config::asio::message_type;

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr uint8_t kMessageData = 1;  // the binary opcodes, server and client
constexpr auto kRetryInterval = std::chrono::milliseconds(5);
constexpr auto kDropReportInterval = std::chrono::seconds(1);

enum Level { kInfo = 0, kWarning = 1, kError = 2 };

void put_u32(std::string& out, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_u64(std::string& out, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) out[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}
uint32_t get_u32(const std::string& in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t{static_cast<uint8_t>(in[at + i])} << (8 * i);
  return v;
}

std::string text_of_bytes(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g MiB", bytes / (1024.0 * 1024.0));
  return buf;
}

}  // namespace

struct Server::Impl {
  struct Queued {
    ChannelId channel;
    WsServer::message_ptr message;
  };

  struct Client {
    uint64_t id = 0;
    Hdl hdl;
    std::string remote;
    // Guarded by Impl::mutex.
    std::map<uint32_t, ChannelId> subscriptions;    // subscription id -> channel
    std::map<ChannelId, uint32_t> subscription_of;  // channel -> subscription id
    std::map<uint32_t, ClientChannel> advertised;   // the client's channels
    bool wants_graph = false;
    // Guarded by queue_mutex.
    std::mutex queue_mutex;
    std::deque<Queued> queue;
    size_t queued_bytes = 0;
    bool flush_posted = false;
    std::map<ChannelId, uint64_t> dropped;  // since the last report
  };

  struct Channel {
    ChannelInfo info;
    uint64_t queued = 0;
    uint64_t dropped = 0;
    uint32_t subscribers = 0;
  };

  Impl(ServerOptions o, ServerCallbacks c) : options(std::move(o)), callbacks(std::move(c)) {}

  ServerOptions options;
  ServerCallbacks callbacks;
  WsServer ws;
  std::thread thread;
  std::atomic<bool> stopped{false};
  uint16_t bound_port = 0;

  // Channels and clients; never held while calling a callback or websocketpp.
  mutable std::mutex mutex;
  std::map<ChannelId, Channel> channels;
  ChannelId next_channel = 1;
  std::map<Hdl, std::shared_ptr<Client>, std::owner_less<Hdl>> clients;
  uint64_t clients_seen = 0;
  uint64_t queued_total = 0;  // removed channels' too
  uint64_t dropped_total = 0;
  ConnectionGraph graph;

  std::unique_ptr<asio::steady_timer> retry_timer;
  std::unique_ptr<asio::steady_timer> report_timer;
  bool retry_armed = false;  // network thread only

  void log(int level, const std::string& text) const {
    if (callbacks.log) callbacks.log(level, text);
  }

  // ---- sending (network thread) -------------------------------------------

  void send_text(const Hdl& hdl, const Json& j) {
    websocketpp::lib::error_code ec;
    ws.send(hdl, j.dump(-1, ' ', false, Json::error_handler_t::replace),
            websocketpp::frame::opcode::text, ec);
  }

  void send_status(const Hdl& hdl, int level, const std::string& message,
                   const std::string& id = {}) {
    Json j{{"op", "status"}, {"level", level}, {"message", message}};
    if (!id.empty()) j["id"] = id;
    send_text(hdl, j);
  }

  static Json channel_json(ChannelId id, const ChannelInfo& c) {
    return Json{{"id", id},
                {"topic", c.topic},
                {"encoding", c.encoding},
                {"schemaName", c.schema_name},
                {"schema", c.schema},
                {"schemaEncoding", c.schema_encoding}};
  }

  // Hands a client's queue to its connection while the socket layer holds
  // less than socket_buffer_bytes; what stays is retried on a timer.
  bool flush(const std::shared_ptr<Client>& client) {
    websocketpp::lib::error_code ec;
    WsServer::connection_ptr con = ws.get_con_from_hdl(client->hdl, ec);
    const bool open = !ec && con->get_state() == websocketpp::session::state::open;
    // What fits now is taken out under the lock and sent without it: the DDS
    // listeners queue on the same mutex, and websocketpp copies as it frames.
    const size_t room = open ? options.socket_buffer_bytes -
                                   std::min(options.socket_buffer_bytes, con->get_buffered_amount())
                             : 0;
    std::vector<WsServer::message_ptr> batch;
    bool more = false;
    {
      std::lock_guard lock(client->queue_mutex);
      client->flush_posted = false;
      if (!open) {
        client->queue.clear();
        client->queued_bytes = 0;
        return false;
      }
      size_t taken = 0;
      while (!client->queue.empty() && taken < room) {
        const size_t size = client->queue.front().message->get_payload().size();
        taken += size;
        client->queued_bytes -= size;
        batch.push_back(std::move(client->queue.front().message));
        client->queue.pop_front();
      }
      more = !client->queue.empty();
    }
    for (const auto& message : batch) (void)con->send(message);
    return more;
  }

  void arm_retry() {
    if (retry_armed || stopped) return;
    retry_armed = true;
    retry_timer->expires_after(kRetryInterval);
    retry_timer->async_wait([this](const asio::error_code& ec) {
      retry_armed = false;
      if (ec || stopped) return;
      bool pending = false;
      for (const auto& c : clients_snapshot()) pending = flush(c) || pending;
      if (pending) arm_retry();
    });
  }

  void arm_report() {
    report_timer->expires_after(kDropReportInterval);
    report_timer->async_wait([this](const asio::error_code& ec) {
      if (ec || stopped) return;
      report_drops();
      arm_report();
    });
  }

  void report_drops() {
    for (const auto& c : clients_snapshot()) {
      std::map<ChannelId, uint64_t> dropped;
      {
        std::lock_guard lock(c->queue_mutex);
        dropped.swap(c->dropped);
      }
      if (dropped.empty()) continue;
      std::string list;
      uint64_t total = 0;
      {
        std::lock_guard lock(mutex);
        for (const auto& [id, n] : dropped) {
          auto it = channels.find(id);
          list += (list.empty() ? "" : ", ") + std::to_string(n) + " on " +
                  (it != channels.end() ? it->second.info.topic : "a removed channel");
          total += n;
        }
      }
      const std::string text = "dropped " + std::to_string(total) +
                               " messages for this connection in the last second (" + list +
                               "): it reads slower than they arrive, and its queue holds " +
                               text_of_bytes(static_cast<double>(options.client_queue_bytes)) +
                               "; subscribe to fewer topics or read faster";
      send_status(c->hdl, kWarning, text, "dropped");
      log(kWarning, "client " + std::to_string(c->id) + " (" + c->remote + "): " + text);
    }
  }

  std::vector<std::shared_ptr<Client>> clients_snapshot() {
    std::lock_guard lock(mutex);
    std::vector<std::shared_ptr<Client>> out;
    out.reserve(clients.size());
    for (const auto& [hdl, c] : clients) out.push_back(c);
    return out;
  }

  std::shared_ptr<Client> client_of(const Hdl& hdl) {
    std::lock_guard lock(mutex);
    auto it = clients.find(hdl);
    return it == clients.end() ? nullptr : it->second;
  }

  // ---- connections (network thread) ---------------------------------------

  bool validate(const Hdl& hdl) {
    WsServer::connection_ptr con = ws.get_con_from_hdl(hdl);
    for (const auto& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    log(kWarning, "refused a connection from " + con->get_remote_endpoint() +
                      ": it did not ask for the subprotocol " + kSubprotocol);
    return false;
  }

  void on_open(const Hdl& hdl) {
    auto client = std::make_shared<Client>();
    client->hdl = hdl;
    client->remote = ws.get_con_from_hdl(hdl)->get_remote_endpoint();
    Json channel_list = Json::array();
    {
      std::lock_guard lock(mutex);
      client->id = ++clients_seen;
      clients[hdl] = client;
      for (const auto& [id, c] : channels) channel_list.push_back(channel_json(id, c.info));
    }
    Json capabilities = Json::array();
    if (!options.client_encodings.empty()) capabilities.push_back("clientPublish");
    if (options.connection_graph) capabilities.push_back("connectionGraph");
    Json info{{"op", "serverInfo"},           {"name", options.name},
              {"capabilities", capabilities}, {"supportedEncodings", options.client_encodings},
              {"metadata", options.metadata}, {"sessionId", std::to_string(clients_seen)}};
    send_text(hdl, info);
    send_text(hdl, Json{{"op", "advertise"}, {"channels", channel_list}});
    log(kInfo, "client " + std::to_string(client->id) + " connected from " + client->remote);
  }

  void on_close(const Hdl& hdl) {
    std::shared_ptr<Client> client;
    std::vector<ChannelId> orphaned;
    {
      std::lock_guard lock(mutex);
      auto it = clients.find(hdl);
      if (it == clients.end()) return;
      client = it->second;
      clients.erase(it);
      for (const auto& [sub, channel] : client->subscriptions) {
        auto c = channels.find(channel);
        if (c != channels.end() && --c->second.subscribers == 0) orphaned.push_back(channel);
      }
    }
    for (ChannelId id : orphaned) {
      if (callbacks.on_last_unsubscribed) callbacks.on_last_unsubscribed(id);
    }
    log(kInfo, "client " + std::to_string(client->id) + " (" + client->remote + ") left");
  }

  void on_message(const Hdl& hdl, const WsServer::message_ptr& msg) {
    auto client = client_of(hdl);
    if (!client) return;
    const std::string& payload = msg->get_payload();
    if (msg->get_opcode() == websocketpp::frame::opcode::binary) {
      on_binary(*client, payload);
      return;
    }
    Json j;
    try {
      j = Json::parse(payload);
    } catch (const Json::exception& e) {
      send_status(hdl, kError, std::string("a text message that is not JSON: ") + e.what());
      return;
    }
    const std::string op = j.is_object() && j.contains("op") && j["op"].is_string()
                               ? j["op"].get<std::string>()
                               : std::string();
    try {
      if (op == "subscribe") {
        subscribe(*client, j.at("subscriptions"));
      } else if (op == "unsubscribe") {
        unsubscribe(*client, j.at("subscriptionIds"));
      } else if (op == "advertise") {
        client_advertise(*client, j.at("channels"));
      } else if (op == "unadvertise") {
        std::lock_guard lock(mutex);
        for (const auto& id : j.at("channelIds")) client->advertised.erase(id.get<uint32_t>());
      } else if (op == "subscribeConnectionGraph" && options.connection_graph) {
        ConnectionGraph now;
        {
          std::lock_guard lock(mutex);
          client->wants_graph = true;
          now = graph;
        }
        send_text(hdl, graph_update(ConnectionGraph{}, now));
      } else if (op == "unsubscribeConnectionGraph") {
        std::lock_guard lock(mutex);
        client->wants_graph = false;
      } else {
        send_status(hdl, kError,
                    "operation '" + op +
                        "' is not one this server offers (it offers subscribe, unsubscribe, "
                        "advertise, unadvertise" +
                        (options.connection_graph ? ", subscribeConnectionGraph" : "") + ")");
      }
    } catch (const Json::exception& e) {
      send_status(hdl, kError, "'" + op + "' message not understood: " + e.what());
    }
  }

  void subscribe(Client& client, const Json& list) {
    std::vector<ChannelId> first;
    std::vector<std::string> errors;
    {
      std::lock_guard lock(mutex);
      for (const auto& s : list) {
        const auto id = s.at("id").get<uint32_t>();
        const auto channel = s.at("channelId").get<ChannelId>();
        auto c = channels.find(channel);
        if (c == channels.end()) {
          errors.push_back("subscription " + std::to_string(id) + ": no channel " +
                           std::to_string(channel) + " is advertised");
        } else if (client.subscriptions.count(id) != 0) {
          errors.push_back("subscription " + std::to_string(id) + " is in use already");
        } else if (client.subscription_of.count(channel) != 0) {
          errors.push_back("channel " + std::to_string(channel) + " (" + c->second.info.topic +
                           ") is subscribed already, as subscription " +
                           std::to_string(client.subscription_of[channel]));
        } else {
          client.subscriptions[id] = channel;
          client.subscription_of[channel] = id;
          if (c->second.subscribers++ == 0) first.push_back(channel);
        }
      }
    }
    for (const auto& e : errors) send_status(client.hdl, kError, e);
    for (ChannelId id : first) {
      if (callbacks.on_first_subscriber) callbacks.on_first_subscriber(id);
    }
  }

  void unsubscribe(Client& client, const Json& ids) {
    std::vector<ChannelId> last;
    {
      std::lock_guard lock(mutex);
      for (const auto& v : ids) {
        auto it = client.subscriptions.find(v.get<uint32_t>());
        if (it == client.subscriptions.end()) continue;
        const ChannelId channel = it->second;
        client.subscription_of.erase(channel);
        client.subscriptions.erase(it);
        auto c = channels.find(channel);
        if (c != channels.end() && --c->second.subscribers == 0) last.push_back(channel);
      }
    }
    for (ChannelId id : last) {
      if (callbacks.on_last_unsubscribed) callbacks.on_last_unsubscribed(id);
    }
  }

  void client_advertise(Client& client, const Json& list) {
    for (const auto& ch : list) {
      ClientChannel c;
      c.client = client.id;
      c.id = ch.at("id").get<uint32_t>();
      c.topic = ch.at("topic").get<std::string>();
      c.encoding = ch.at("encoding").get<std::string>();
      c.schema_name = ch.value("schemaName", std::string());
      std::string why;
      const auto& encodings = options.client_encodings;
      if (encodings.empty()) {
        why = "this server does not take messages from clients";
      } else if (std::find(encodings.begin(), encodings.end(), c.encoding) == encodings.end()) {
        why = "encoding '" + c.encoding + "' is not one this server takes (" +
              Json(encodings).dump() + ")";
      } else if (callbacks.on_client_advertise) {
        why = callbacks.on_client_advertise(c);
      }
      if (!why.empty()) {
        send_status(client.hdl, kError, "cannot publish on '" + c.topic + "': " + why);
        continue;
      }
      std::lock_guard lock(mutex);
      client.advertised[c.id] = c;
    }
  }

  void on_binary(Client& client, const std::string& payload) {
    if (payload.size() < 5 || static_cast<uint8_t>(payload[0]) != kMessageData) {
      send_status(client.hdl, kError,
                  "a binary message this server does not take (opcode " +
                      std::to_string(payload.empty() ? 0 : static_cast<uint8_t>(payload[0])) +
                      ", " + std::to_string(payload.size()) +
                      " bytes): only client message data (opcode 1) is taken");
      return;
    }
    const uint32_t id = get_u32(payload, 1);
    ClientChannel channel;
    {
      std::lock_guard lock(mutex);
      auto it = client.advertised.find(id);
      if (it == client.advertised.end()) {
        send_status(client.hdl, kError,
                    "message on client channel " + std::to_string(id) +
                        ", which this connection has not advertised (or which was refused)");
        return;
      }
      channel = it->second;
    }
    if (!callbacks.on_client_message) return;
    const std::string why = callbacks.on_client_message(
        channel, reinterpret_cast<const uint8_t*>(payload.data()) + 5, payload.size() - 5);
    if (!why.empty()) {
      send_status(client.hdl, kError, "message on '" + channel.topic + "' not published: " + why);
    }
  }

  static Json graph_update(const ConnectionGraph& before, const ConnectionGraph& now) {
    Json published = Json::array();
    Json subscribed = Json::array();
    Json removed = Json::array();
    for (const auto& [topic, ids] : now.published) {
      auto it = before.published.find(topic);
      if (it == before.published.end() || it->second != ids) {
        published.push_back(Json{{"name", topic}, {"publisherIds", ids}});
      }
    }
    for (const auto& [topic, ids] : now.subscribed) {
      auto it = before.subscribed.find(topic);
      if (it == before.subscribed.end() || it->second != ids) {
        subscribed.push_back(Json{{"name", topic}, {"subscriberIds", ids}});
      }
    }
    std::set<std::string> gone;
    for (const auto& [topic, ids] : before.published) gone.insert(topic);
    for (const auto& [topic, ids] : before.subscribed) gone.insert(topic);
    for (const auto& topic : gone) {
      if (now.published.count(topic) == 0 && now.subscribed.count(topic) == 0) {
        removed.push_back(topic);
      }
    }
    return Json{{"op", "connectionGraphUpdate"},  {"publishedTopics", published},
                {"subscribedTopics", subscribed}, {"advertisedServices", Json::array()},
                {"removedTopics", removed},       {"removedServices", Json::array()}};
  }
};

Server::Server(ServerOptions options, ServerCallbacks callbacks)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(callbacks))) {
  Impl& m = *impl_;
  m.ws.clear_access_channels(websocketpp::log::alevel::all);
  m.ws.clear_error_channels(websocketpp::log::elevel::all);
  m.ws.init_asio();
  m.ws.set_reuse_addr(true);
  // Small messages at 1 kHz: Nagle's algorithm would hold them for the
  // peer's delayed ACK (tens of milliseconds).
  m.ws.set_socket_init_handler([](const Hdl&, asio::ip::tcp::socket& socket) {
    asio::error_code ignored;
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  });
  m.ws.set_validate_handler([&m](const Hdl& h) { return m.validate(h); });
  m.ws.set_open_handler([&m](const Hdl& h) { m.on_open(h); });
  m.ws.set_close_handler([&m](const Hdl& h) { m.on_close(h); });
  m.ws.set_fail_handler([&m](const Hdl& h) { m.on_close(h); });
  m.ws.set_message_handler(
      [&m](const Hdl& h, const WsServer::message_ptr& msg) { m.on_message(h, msg); });
  asio::error_code aec;
  const auto address = asio::ip::make_address(m.options.address, aec);
  if (aec) {
    throw std::runtime_error("foxglove server: '" + m.options.address +
                             "' is not an IP address (give e.g. 127.0.0.1 or ::1)");
  }
  websocketpp::lib::error_code ec;
  m.ws.listen(asio::ip::tcp::endpoint(address, m.options.port), ec);
  if (ec) {
    throw std::runtime_error("foxglove server: cannot listen on " + m.options.address + ":" +
                             std::to_string(m.options.port) + ": " + ec.message() +
                             (m.options.port != 0 ? " (choose another --port, or 0 for any)" : ""));
  }
  m.bound_port = m.ws.get_local_endpoint(ec).port();
  m.ws.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove server: cannot accept connections: " + ec.message());
  m.retry_timer = std::make_unique<asio::steady_timer>(m.ws.get_io_service());
  m.report_timer = std::make_unique<asio::steady_timer>(m.ws.get_io_service());
  m.arm_report();
  m.thread = std::thread([&m] {
    for (;;) {
      try {
        m.ws.run();
        return;
      } catch (const std::exception& e) {
        // A handler that threw (a bug or a connection's bad state) must not
        // end the server for every other client.
        m.log(kError, std::string("foxglove server: ") + e.what());
      }
    }
  });
}

Server::~Server() {
  stop();
}

uint16_t Server::port() const {
  return impl_->bound_port;
}

ChannelId Server::add_channel(ChannelInfo channel) {
  Impl& m = *impl_;
  ChannelId id = 0;
  Json list = Json::array();
  {
    std::lock_guard lock(m.mutex);
    id = m.next_channel++;
    list.push_back(Impl::channel_json(id, channel));
    m.channels[id] = Impl::Channel{std::move(channel)};
  }
  asio::post(m.ws.get_io_service(), [&m, list] {
    for (const auto& c : m.clients_snapshot()) {
      m.send_text(c->hdl, Json{{"op", "advertise"}, {"channels", list}});
    }
  });
  return id;
}

void Server::remove_channel(ChannelId channel) {
  Impl& m = *impl_;
  {
    std::lock_guard lock(m.mutex);
    if (m.channels.erase(channel) == 0) return;
    for (auto& [hdl, c] : m.clients) {
      auto it = c->subscription_of.find(channel);
      if (it == c->subscription_of.end()) continue;
      c->subscriptions.erase(it->second);
      c->subscription_of.erase(it);
    }
  }
  asio::post(m.ws.get_io_service(), [&m, channel] {
    for (const auto& c : m.clients_snapshot()) {
      m.send_text(c->hdl, Json{{"op", "unadvertise"}, {"channelIds", Json::array({channel})}});
    }
  });
}

void Server::send_message(ChannelId channel, uint64_t timestamp_ns, const uint8_t* data,
                          size_t size) {
  Impl& m = *impl_;
  struct Target {
    std::shared_ptr<Impl::Client> client;
    uint32_t subscription;
  };
  std::vector<Target> targets;
  {
    std::lock_guard lock(m.mutex);
    auto c = m.channels.find(channel);
    if (c == m.channels.end() || c->second.subscribers == 0) return;
    for (const auto& [hdl, client] : m.clients) {
      auto it = client->subscription_of.find(channel);
      if (it != client->subscription_of.end()) targets.push_back({client, it->second});
    }
  }
  uint64_t queued = 0;
  std::map<ChannelId, uint64_t> dropped;  // by the channel of the message dropped
  for (const auto& t : targets) {
    // The frame: opcode, subscription id, timestamp, the bytes unchanged.
    auto msg = std::make_shared<Message>(Message::con_msg_man_ptr(),
                                         websocketpp::frame::opcode::binary, 13 + size);
    std::string& payload = msg->get_raw_payload();
    payload.resize(13 + size);
    payload[0] = static_cast<char>(kMessageData);
    put_u32(payload, 1, t.subscription);
    put_u64(payload, 5, timestamp_ns);
    if (size > 0) std::memcpy(payload.data() + 13, data, size);
    bool post = false;
    {
      std::lock_guard lock(t.client->queue_mutex);
      auto& q = t.client->queue;
      // The newest state matters most to a live view: the oldest go first.
      while (!q.empty() && t.client->queued_bytes + payload.size() > m.options.client_queue_bytes) {
        t.client->queued_bytes -= q.front().message->get_payload().size();
        ++t.client->dropped[q.front().channel];
        ++dropped[q.front().channel];
        q.pop_front();
      }
      if (payload.size() > m.options.client_queue_bytes) {
        ++t.client->dropped[channel];
        ++dropped[channel];
        continue;
      }
      t.client->queued_bytes += payload.size();
      q.push_back({channel, std::move(msg)});
      ++queued;
      post = !t.client->flush_posted;
      t.client->flush_posted = true;
    }
    if (post) {
      asio::post(m.ws.get_io_service(), [&m, client = t.client] {
        if (m.flush(client)) m.arm_retry();
      });
    }
  }
  std::lock_guard lock(m.mutex);
  m.queued_total += queued;
  if (auto c = m.channels.find(channel); c != m.channels.end()) c->second.queued += queued;
  for (const auto& [id, n] : dropped) {
    m.dropped_total += n;
    if (auto c = m.channels.find(id); c != m.channels.end()) c->second.dropped += n;
  }
}

void Server::set_graph(ConnectionGraph graph) {
  Impl& m = *impl_;
  ConnectionGraph before;
  {
    std::lock_guard lock(m.mutex);
    if (m.graph == graph) return;
    before = std::move(m.graph);
    m.graph = graph;
  }
  asio::post(m.ws.get_io_service(), [&m, before = std::move(before), now = std::move(graph)] {
    const Json update = Impl::graph_update(before, now);
    for (const auto& c : m.clients_snapshot()) {
      bool wants = false;
      {
        std::lock_guard lock(m.mutex);
        wants = c->wants_graph;
      }
      if (wants) m.send_text(c->hdl, update);
    }
  });
}

ServerStats Server::stats() const {
  const Impl& m = *impl_;
  std::lock_guard lock(m.mutex);
  ServerStats s;
  s.clients = static_cast<uint32_t>(m.clients.size());
  s.clients_seen = m.clients_seen;
  s.queued = m.queued_total;
  s.dropped = m.dropped_total;
  for (const auto& [id, c] : m.channels) {
    s.channels[id] = ChannelStats{c.info.topic, c.queued, c.dropped, c.subscribers};
  }
  return s;
}

void Server::stop() {
  Impl& m = *impl_;
  if (m.stopped.exchange(true)) return;
  asio::post(m.ws.get_io_service(), [&m] {
    websocketpp::lib::error_code ec;
    m.ws.stop_listening(ec);
    m.retry_timer->cancel();
    m.report_timer->cancel();
    for (const auto& c : m.clients_snapshot()) {
      m.ws.close(c->hdl, websocketpp::close::status::going_away, "server stopping", ec);
    }
  });
  // Connections get a moment to close cleanly, then the loop is stopped.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (std::chrono::steady_clock::now() < deadline) {
    {
      std::lock_guard lock(m.mutex);
      if (m.clients.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  m.ws.stop();
  if (m.thread.joinable()) m.thread.join();
}

}  // namespace armstack::foxglove_ws
