#include "ws_probe.hpp"

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

namespace armstack::bench {

using Client = websocketpp::client<websocketpp::config::asio_client>;

struct WsProbe::Impl {
  Client client;
  std::thread thread;
  std::string topic;
  std::function<void(uint64_t, const uint8_t*, size_t)> on_message;
  std::atomic<bool> subscribed{false};
};

WsProbe::WsProbe(const std::string& url, const std::string& topic,
                 std::function<void(uint64_t, const uint8_t*, size_t)> on_message)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.topic = topic;
  m.on_message = std::move(on_message);
  m.client.clear_access_channels(websocketpp::log::alevel::all);
  m.client.clear_error_channels(websocketpp::log::elevel::all);
  m.client.init_asio();
  m.client.set_socket_init_handler(
      [](const websocketpp::connection_hdl&, asio::ip::tcp::socket& s) {
        asio::error_code ignored;
        s.set_option(asio::ip::tcp::no_delay(true), ignored);
      });
  m.client.set_message_handler(
      [&m](const websocketpp::connection_hdl& hdl, const Client::message_ptr& msg) {
        const std::string& p = msg->get_payload();
        if (msg->get_opcode() == websocketpp::frame::opcode::binary) {
          if (p.size() < 13 || p[0] != 1) return;
          uint64_t t = 0;
          for (int i = 0; i < 8; ++i) t |= uint64_t{static_cast<uint8_t>(p[5 + i])} << (8 * i);
          m.on_message(t, reinterpret_cast<const uint8_t*>(p.data()) + 13, p.size() - 13);
          return;
        }
        const auto j = nlohmann::json::parse(p, nullptr, false);
        if (m.subscribed || !j.is_object() || j.value("op", "") != "advertise") return;
        for (const auto& c : j["channels"]) {
          if (c.value("topic", "") != m.topic) continue;
          const nlohmann::json sub{{"op", "subscribe"},
                                   {"subscriptions", {{{"id", 1}, {"channelId", c["id"]}}}}};
          websocketpp::lib::error_code ec;
          m.client.send(hdl, sub.dump(), websocketpp::frame::opcode::text, ec);
          m.subscribed = !ec;
        }
      });
  websocketpp::lib::error_code ec;
  Client::connection_ptr con = m.client.get_connection(url, ec);
  if (ec) throw std::runtime_error("ws probe: " + url + ": " + ec.message());
  con->add_subprotocol("foxglove.websocket.v1");
  m.client.connect(con);
  m.thread = std::thread([&m] { m.client.run(); });
}

WsProbe::~WsProbe() {
  impl_->client.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

bool WsProbe::wait_subscribed(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!impl_->subscribed && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return impl_->subscribed;
}

}  // namespace armstack::bench
