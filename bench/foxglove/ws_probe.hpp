#pragma once
// A minimal Foxglove WebSocket client for bench_foxglove: connects with the
// protocol's subprotocol, subscribes to one topic once it is advertised and
// calls on_message(timestamp_ns, data, size) from its own thread for each
// message (the bytes after the message header).
// C++17, like the websocketpp it is built on.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace armstack::bench {

class WsProbe {
 public:
  WsProbe(const std::string& url, const std::string& topic,
          std::function<void(uint64_t timestamp_ns, const uint8_t* data, size_t size)> on_message);
  ~WsProbe();
  WsProbe(const WsProbe&) = delete;
  WsProbe& operator=(const WsProbe&) = delete;
  // True once the subscription was sent (within `timeout_s`).
  bool wait_subscribed(double timeout_s);
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armstack::bench
