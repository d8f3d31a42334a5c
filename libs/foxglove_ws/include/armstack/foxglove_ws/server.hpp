#pragma once
// A server of the Foxglove WebSocket protocol v1 (subprotocol
// "foxglove.websocket.v1", as @foxglove/ws-protocol's spec describes it)
// that knows nothing of DDS: its owner adds channels, hands it messages and
// answers what clients publish.
//
// Threads: the server runs its own network thread. add_channel,
// remove_channel, send_message and set_graph may be called from any thread
// and never wait for a client: every client has a bounded send queue, and a
// message that does not fit pushes out that client's oldest ones, which are
// counted per channel, logged and reported to the client in a "status"
// message once a second. The callbacks run on the network thread.
//
// This header is C++17: its implementation is compiled as C++17, the newest
// standard websocketpp 0.8 compiles with.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace armstack::foxglove_ws {

using ChannelId = uint32_t;

// What a channel advertises (the protocol's Channel without its id).
struct ChannelInfo {
  std::string topic;
  std::string encoding;  // "cdr"
  std::string schema_name;
  std::string schema;           // e.g. the type's OMG IDL
  std::string schema_encoding;  // "omgidl"
};

// A channel a client advertised for publishing.
struct ClientChannel {
  uint64_t client = 0;  // the connection, as ServerStats numbers it
  uint32_t id = 0;      // the client's own channel id
  std::string topic;
  std::string encoding;  // "cdr" or "json"
  std::string schema_name;
};

// Topic name -> ids of the nodes publishing / subscribing it.
struct ConnectionGraph {
  std::map<std::string, std::set<std::string>> published;
  std::map<std::string, std::set<std::string>> subscribed;
  bool operator==(const ConnectionGraph& other) const {
    return published == other.published && subscribed == other.subscribed;
  }
};

struct ServerOptions {
  std::string name = "armstack";
  std::string address = "127.0.0.1";  // loopback unless another address is asked for
  uint16_t port = 8765;               // 0: any free port (see Server::port())
  // Per client: bytes of messages waiting for the connection, beyond which
  // the oldest are dropped; and bytes handed to the socket layer at most.
  size_t client_queue_bytes = size_t{4} << 20;
  size_t socket_buffer_bytes = size_t{1} << 20;
  // Encodings clients may publish in ("cdr", "json"); empty: no clientPublish.
  std::vector<std::string> client_encodings;
  bool connection_graph = true;
  std::map<std::string, std::string> metadata;  // serverInfo's
};

struct ServerCallbacks {
  // A channel got its first subscriber, or lost its last one.
  std::function<void(ChannelId)> on_first_subscriber;
  std::function<void(ChannelId)> on_last_unsubscribed;
  // A client advertises a channel: empty to accept, else why not (sent to
  // the client as an error status).
  std::function<std::string(const ClientChannel&)> on_client_advertise;
  // A message on an accepted client channel: empty when published, else why
  // not (sent to the client as an error status).
  std::function<std::string(const ClientChannel&, const uint8_t* data, size_t size)>
      on_client_message;
  // Log lines: level 0 info, 1 warning, 2 error.
  std::function<void(int level, const std::string& text)> log;
};

struct ChannelStats {
  std::string topic;
  uint64_t queued = 0;   // messages queued for connections (all clients)
  uint64_t dropped = 0;  // of this channel's, pushed out unsent by newer ones (slow connections)
  uint32_t subscribers = 0;
};

struct ServerStats {
  uint32_t clients = 0;
  uint64_t clients_seen = 0;
  uint64_t queued = 0;  // every channel's, removed ones' too
  uint64_t dropped = 0;
  std::map<ChannelId, ChannelStats> channels;
};

class Server {
 public:
  // Binds and starts listening; throws std::runtime_error saying what and
  // where when the address cannot be used (e.g. the port is taken).
  Server(ServerOptions options, ServerCallbacks callbacks);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // The port listened on (the one given, or the one the system chose for 0).
  [[nodiscard]] uint16_t port() const;

  ChannelId add_channel(ChannelInfo channel);
  void remove_channel(ChannelId channel);
  // Sends to every subscriber of `channel`; `timestamp_ns` is the message's
  // time (e.g. its source timestamp). Never blocks on a connection.
  void send_message(ChannelId channel, uint64_t timestamp_ns, const uint8_t* data, size_t size);
  // Clients that asked for the connection graph get what changed.
  void set_graph(ConnectionGraph graph);

  [[nodiscard]] ServerStats stats() const;
  // Closes every connection and the listening socket. Idempotent.
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armstack::foxglove_ws
