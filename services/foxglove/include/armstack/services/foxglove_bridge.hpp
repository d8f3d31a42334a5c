#pragma once
// Every DDS topic of a domain, live in Foxglove: a Foxglove WebSocket server
// (libs/foxglove_ws) fed from DDS discovery, with no compiled-in types.
//
// - Each topic with a writer becomes a channel ("cdr", "omgidl", the type's
//   IDL as the recorder writes it), advertised when its first writer appears
//   and unadvertised when its last one goes.
// - A channel's DDS reader exists while a client subscribes to it; samples
//   go out with their source timestamp, bytes unchanged, through each
//   client's bounded queue (a slow client loses its own oldest messages,
//   never delays the reader or other clients).
// - Clients may publish on <robot>/goal, <robot>/program and <robot>/cancel,
//   in CDR (checked against the type before it reaches DDS) or JSON (the
//   fields as `armstack topic echo --json` prints them; the stamp is filled
//   in here); other topics are refused with a status message.
// - The connection graph is DDS discovery: publishers and subscribers of
//   each topic, by participant.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "armstack/dds/entity.hpp"
#include "armstack/foxglove_ws/server.hpp"
#include "armstack/runtime/service.hpp"

namespace armstack::services {

struct FoxgloveBridgeOptions {
  std::string address = "127.0.0.1";  // loopback unless another is asked for
  uint16_t port = 8765;               // 0: any free port
  std::string topics;                 // regex on topic names; empty: every topic
  std::string exclude;                // regex; empty: none
  size_t client_queue_bytes = size_t{4} << 20;
  bool client_publish = true;
  std::chrono::milliseconds type_lookup_timeout{2000};
};

class FoxgloveBridge {
 public:
  // log(level, text): 0 info, 1 warning, 2 error. Throws std::runtime_error
  // when the server cannot listen, std::invalid_argument for a bad regex.
  FoxgloveBridge(const dds::Participant& participant, FoxgloveBridgeOptions options,
                 std::function<void(int, const std::string&)> log);
  ~FoxgloveBridge();  // stop()
  FoxgloveBridge(const FoxgloveBridge&) = delete;
  FoxgloveBridge& operator=(const FoxgloveBridge&) = delete;

  [[nodiscard]] uint16_t port() const;
  // "ws://127.0.0.1:8765"
  [[nodiscard]] std::string url() const;
  [[nodiscard]] foxglove_ws::ServerStats stats() const;
  // Topics advertised now, sorted.
  [[nodiscard]] std::vector<std::string> topics() const;
  // "ws://127.0.0.1:8765: 1 client, 14 channels, 0 dropped"
  [[nodiscard]] std::string summary() const;
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The foxglove service: a FoxgloveBridge in a deployment, its summary as
// the health detail.
class Foxglove final : public runtime::Service {
 public:
  Foxglove(const runtime::ServiceContext& context, FoxgloveBridgeOptions options);
  [[nodiscard]] std::string_view name() const override { return "foxglove"; }
  void run(const runtime::StopSource& stop) override;

 private:
  const dds::Participant& participant_;
  std::shared_ptr<spdlog::logger> log_;
  FoxgloveBridgeOptions options_;
};

}  // namespace armstack::services
