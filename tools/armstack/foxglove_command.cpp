// armstack foxglove: every topic of a domain, live in Foxglove, over the
// Foxglove WebSocket protocol (services/foxglove).
#include <iostream>
#include <mutex>

#include "armstack/runtime/stop.hpp"
#include "armstack/services/foxglove_bridge.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {

Run add_foxglove_command(CLI::App& app) {
  struct Options {
    BusOptions bus;
    services::FoxgloveBridgeOptions bridge;
    bool no_client_publish = false;
    double queue_mb = 4;
    double duration = 0;
  };
  auto o = std::make_shared<Options>();
  app.add_option("--port", o->bridge.port, "TCP port (default 8765; 0: any free port)");
  app.add_option("--address", o->bridge.address,
                 "address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 or :: "
                 "lets other machines connect, and publish goals unless --no-client-publish)");
  app.add_option("--topics", o->bridge.topics, "offer topics matching this regex (default: all)");
  app.add_option("--exclude", o->bridge.exclude, "do not offer topics matching this regex");
  app.add_flag("--no-client-publish", o->no_client_publish,
               "clients may not publish (no goals, programs or cancels from Foxglove)");
  app.add_option("--queue-mb", o->queue_mb,
                 "per client: megabytes of messages waiting for a slow connection before its "
                 "oldest are dropped (default 4)")
      ->check(positive());
  app.add_option("--duration", o->duration, "stop after S seconds (default: until SIGINT/SIGTERM)")
      ->check(non_negative());
  add_bus_options(app, o->bus, false);
  return [o]() -> int {
    runtime::StopSource stop;
    // Before the participant: Cyclone's threads inherit the blocked signals.
    runtime::SignalStopper signals(stop);
    o->bridge.client_publish = !o->no_client_publish;
    o->bridge.client_queue_bytes = static_cast<size_t>(o->queue_mb * 1024 * 1024);
    auto participant = make_participant(o->bus);
    auto log_mutex = std::make_shared<std::mutex>();
    std::unique_ptr<services::FoxgloveBridge> bridge;
    try {
      bridge = std::make_unique<services::FoxgloveBridge>(
          *participant, o->bridge, [log_mutex](int level, const std::string& text) {
            std::lock_guard lock(*log_mutex);
            std::cerr << "foxglove: "
                      << (level == 1   ? "warning: "
                          : level == 2 ? "error: "
                                       : "")
                      << text << "\n";
          });
    } catch (const std::invalid_argument& e) {
      std::cerr << "armstack foxglove: " << e.what() << "\n";
      return kFailure;
    } catch (const std::runtime_error& e) {
      std::cerr << "armstack foxglove: " << e.what() << "\n";
      return kFailure;
    }
    {
      std::lock_guard lock(*log_mutex);
      std::cerr << "foxglove: serving " << bridge->url() << " for DDS domain "
                << participant->domain_id()
                << " (in Foxglove: Open connection, Foxglove WebSocket, this URL)" << std::endl;
    }
    const auto start = std::chrono::steady_clock::now();
    const auto limit = std::chrono::duration<double>(o->duration);
    while (!stop.wait_for(std::chrono::milliseconds(100))) {
      if (o->duration > 0 && std::chrono::steady_clock::now() - start >= limit) break;
    }
    const auto stats = bridge->stats();
    bridge->stop();
    std::lock_guard lock(*log_mutex);
    std::cerr << "foxglove: " << stats.clients_seen << " client(s) served; ";
    std::cerr << stats.queued << " messages queued for clients, " << stats.dropped
              << " dropped for slow clients\n";
    return kOk;
  };
}

}  // namespace armstack::cli
