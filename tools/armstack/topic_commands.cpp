// armstack topic list|echo|hz: live topics from the builtin topics, generic
// echo and rate of any topic whose writer sends type information.
#include <dds/ddsi/ddsi_serdata.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/error.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "armstack/recording/endpoint.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct LiveOptions {
  uint32_t domain = 0;
  double wait_s = 1.0;
  bool json = false;
  SecurityOptions security;
};

dds::DomainOptions domain_options(const LiveOptions& o) {
  dds::DomainOptions d(o.domain);
  d.security = identity_files(o.security, launch::kOperator);
  return d;
}

void add_live_options(CLI::App& app, LiveOptions& o, const char* wait_help) {
  if (const char* env = std::getenv("ARMSTACK_DOMAIN")) {
    o.domain = static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  }
  app.add_option("--domain", o.domain, "DDS domain id (default: $ARMSTACK_DOMAIN or 0)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--wait", o.wait_s, wait_help)->check(non_negative());
  app.add_flag("--json", o.json, "JSON output");
  add_security_options(app, o.security);
}

// Takes every sample of a builtin endpoint reader and calls fn(endpoint, info).
template <class Fn>
void take_endpoints(dds_entity_t reader, Fn&& fn) {
  for (;;) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      fn(*static_cast<const dds_builtintopic_endpoint_t*>(samples[i]), infos[i]);
    }
    (void)dds_return_loan(reader, samples, n);
    if (n < 16) return;
  }
}

// A reader of topic `name` whose type comes from a remote writer's type
// information, with the writer's reliability and durability.
struct GenericReader {
  dds::Entity topic;
  dds::Entity reader;
  std::optional<dyntype::Codec> codec;
  std::string type_name;
};

std::optional<GenericReader> discover(const dds::Participant& participant, const std::string& name,
                                      double wait_s) {
  dds::Entity pubs(dds::check(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "create DCPSPublication reader"));
  const auto deadline = Clock::now() + std::chrono::duration<double>(wait_s);
  std::string why_not;  // of the last writer whose type could not be had
  std::optional<GenericReader> out;
  while (!out && Clock::now() < deadline) {
    take_endpoints(pubs.handle(), [&](const dds_builtintopic_endpoint_t& ep,
                                      const dds_sample_info_t& info) {
      if (out || !info.valid_data || name != ep.topic_name) return;
      // The writer's type: from its type information, else (Fast DDS sends
      // none, Cyclone cannot rebuild some) the type compiled into armstack.
      recording::DiscoveredType type;
      try {
        type = recording::create_topic_for(participant.handle(),
                                           const_cast<dds_builtintopic_endpoint_t&>(ep),
                                           std::chrono::seconds(5), /*compiled_fallback=*/true);
      } catch (const std::runtime_error& e) {
        why_not = e.what();
        return;
      }
      GenericReader g;
      g.type_name = ep.type_name;
      g.topic = dds::Entity(type.topic);
      g.codec.emplace(std::move(type.library));
      dds_reliability_kind_t rel = DDS_RELIABILITY_BEST_EFFORT;
      dds_duration_t blocking = 0;
      dds_durability_kind_t dur = DDS_DURABILITY_VOLATILE;
      dds_qos_t* q = dds_create_qos();
      if (dds_qget_reliability(ep.qos, &rel, &blocking)) dds_qset_reliability(q, rel, blocking);
      if (dds_qget_durability(ep.qos, &dur) && dur != DDS_DURABILITY_VOLATILE) {
        dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      }
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 256);
      dds::set_every_partition(q);  // motor commands travel per joint
      const dds_entity_t r = dds_create_reader(participant.handle(), g.topic.handle(), q, nullptr);
      g.reader = dds::Entity(
          dds::check_endpoint(r, participant.handle(), dds::EndpointRole::reader, name, q));
      dds_delete_qos(q);
      out = std::move(g);
    });
    if (!out) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!out) {
    std::cerr << "topic: no writer of " << name << " with type information within " << wait_s
              << " s" << (why_not.empty() ? "" : " (" + why_not + ")") << "\n";
  }
  return out;
}

// Waits up to `timeout` for data; calls fn(bytes, info) for each valid sample.
template <class Fn>
void take_raw(dds_entity_t waitset, dds_entity_t reader, std::chrono::nanoseconds timeout,
              Fn&& fn) {
  (void)dds_waitset_wait(waitset, nullptr, 0, timeout.count());
  for (;;) {
    ddsi_serdata* data[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_takecdr(reader, data, 16, infos, DDS_ANY_STATE);
    if (n <= 0) return;
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        std::vector<uint8_t> bytes(ddsi_serdata_size(data[i]));
        ddsi_serdata_to_ser(data[i], 0, bytes.size(), bytes.data());
        fn(bytes, infos[i]);
      }
      ddsi_serdata_unref(data[i]);
    }
    if (n < 16) return;
  }
}

int run_list(const LiveOptions& o) {
  const dds::Participant participant(domain_options(o));
  dds::Entity pubs(dds::check(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "create DCPSPublication reader"));
  dds::Entity subs(dds::check(
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr),
      "create DCPSSubscription reader"));
  // Discovery of every peer takes a moment: collect for --wait seconds.
  struct Row {
    std::string type;
    std::map<std::string, bool> writers, readers;  // by endpoint GUID: alive
  };
  std::map<std::string, Row> topics;
  auto key = [](const dds_builtintopic_endpoint_t& ep) {
    return std::string(reinterpret_cast<const char*>(ep.key.v), sizeof ep.key.v);
  };
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.wait_s);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    take_endpoints(pubs.handle(), [&](const auto& ep, const dds_sample_info_t& info) {
      if (!info.valid_data) {
        for (auto& [n, row] : topics) row.writers.erase(key(ep));
        return;
      }
      Row& row = topics[ep.topic_name];
      row.type = ep.type_name;
      row.writers[key(ep)] = info.instance_state == DDS_IST_ALIVE;
    });
    take_endpoints(subs.handle(), [&](const auto& ep, const dds_sample_info_t& info) {
      if (!info.valid_data) {
        for (auto& [n, row] : topics) row.readers.erase(key(ep));
        return;
      }
      Row& row = topics[ep.topic_name];
      if (row.type.empty()) row.type = ep.type_name;
      row.readers[key(ep)] = info.instance_state == DDS_IST_ALIVE;
    });
  } while (Clock::now() < deadline);
  auto alive = [](const std::map<std::string, bool>& m) {
    return static_cast<size_t>(std::count_if(m.begin(), m.end(), [](auto& e) { return e.second; }));
  };
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  size_t width = 5, type_width = 4;  // ROS 2's type names are long
  for (const auto& [name, row] : topics) {
    width = std::max(width, name.size());
    type_width = std::max(type_width, row.type.size());
  }
  if (!o.json) {
    std::printf("%-*s  %-*s %7s %7s\n", static_cast<int>(width), "TOPIC",
                static_cast<int>(type_width), "TYPE", "WRITERS", "READERS");
  }
  for (const auto& [name, row] : topics) {
    const size_t w = alive(row.writers), r = alive(row.readers);
    if (w == 0 && r == 0) continue;
    if (o.json) {
      out.push_back({{"topic", name}, {"type", row.type}, {"writers", w}, {"readers", r}});
    } else {
      std::printf("%-*s  %-*s %7zu %7zu\n", static_cast<int>(width), name.c_str(),
                  static_cast<int>(type_width), row.type.c_str(), w, r);
    }
  }
  if (o.json) std::cout << out.dump() << "\n";
  return kOk;
}

int run_echo(const LiveOptions& o, const std::string& name, uint64_t count) {
  const dds::Participant participant(domain_options(o));
  auto g = discover(participant, name, o.wait_s);
  if (!g) return kTimeout;
  dds::Entity ws(dds_create_waitset(participant.handle()));
  dds::Entity cond(dds::check(dds_create_readcondition(g->reader.handle(), DDS_ANY_STATE),
                              "create read condition"));
  dds::check(dds_waitset_attach(ws.handle(), cond.handle(), 0), "attach");
  uint64_t printed = 0;
  while (count == 0 || printed < count) {
    take_raw(
        ws.handle(), g->reader.handle(), std::chrono::milliseconds(200),
        [&](const std::vector<uint8_t>& bytes, const dds_sample_info_t& info) {
          if (count != 0 && printed >= count) return;
          nlohmann::ordered_json v = g->codec->to_json(bytes);
          if (o.json) {
            std::cout << v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
          } else {
            std::cout << "--- " << name << " (" << g->type_name << ") source time "
                      << info.source_timestamp << "\n"
                      << v.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
          }
          ++printed;
        });
    std::cout.flush();
  }
  return kOk;
}

int run_hz(const LiveOptions& o, const std::string& name, double window_s, double duration_s) {
  const dds::Participant participant(domain_options(o));
  auto g = discover(participant, name, o.wait_s);
  if (!g) return kTimeout;
  dds::Entity ws(dds_create_waitset(participant.handle()));
  dds::Entity cond(dds::check(dds_create_readcondition(g->reader.handle(), DDS_ANY_STATE),
                              "create read condition"));
  dds::check(dds_waitset_attach(ws.handle(), cond.handle(), 0), "attach");
  const auto window =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(window_s));
  std::deque<Clock::time_point> arrivals;
  const auto started = Clock::now();
  auto next_report = started + std::chrono::seconds(1);
  for (;;) {
    take_raw(ws.handle(), g->reader.handle(), std::chrono::milliseconds(50),
             [&](const std::vector<uint8_t>&, const dds_sample_info_t&) {
               arrivals.push_back(Clock::now());
             });
    const auto now = Clock::now();
    while (!arrivals.empty() && arrivals.front() < now - window) arrivals.pop_front();
    const bool last = duration_s > 0 && now - started >= std::chrono::duration<double>(duration_s);
    if (now < next_report && !last) continue;
    next_report += std::chrono::seconds(1);
    // Inter-arrival statistics over the window.
    double mean = 0, m2 = 0, lo = 0, hi = 0;
    size_t n = 0;
    for (size_t i = 1; i < arrivals.size(); ++i) {
      const double dt = std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count();
      lo = n == 0 ? dt : std::min(lo, dt);
      hi = n == 0 ? dt : std::max(hi, dt);
      ++n;
      const double d = dt - mean;
      mean += d / double(n);
      m2 += d * (dt - mean);
    }
    const double rate = n > 0 && mean > 0 ? 1.0 / mean : 0.0;
    const double sd = n > 1 ? std::sqrt(m2 / double(n - 1)) : 0.0;
    if (o.json) {
      nlohmann::ordered_json j{{"topic", name},       {"rate_hz", rate},
                               {"min_s", lo},         {"max_s", hi},
                               {"std_s", sd},         {"samples", arrivals.size()},
                               {"window_s", window_s}};
      std::cout << j.dump() << "\n";
    } else {
      std::printf("%s: %.2f Hz  min %.3f ms  max %.3f ms  std %.3f ms  (%zu samples in %.1f s)\n",
                  name.c_str(), rate, lo * 1e3, hi * 1e3, sd * 1e3, arrivals.size(), window_s);
    }
    std::cout.flush();
    if (last) return kOk;
  }
}

}  // namespace

Run add_topic_command(CLI::App& app) {
  app.require_subcommand(1);
  auto list_o = std::make_shared<LiveOptions>();
  auto echo_o = std::make_shared<LiveOptions>();
  auto hz_o = std::make_shared<LiveOptions>();
  auto topic = std::make_shared<std::string>();
  auto count = std::make_shared<uint64_t>(0);
  auto window = std::make_shared<double>(5.0);
  auto duration = std::make_shared<double>(0.0);
  echo_o->wait_s = hz_o->wait_s = 10.0;

  CLI::App* list = app.add_subcommand("list", "live topics with type, writers and readers");
  add_live_options(*list, *list_o, "collect discovery for S seconds (default 1)");
  CLI::App* echo = app.add_subcommand("echo", "print the samples of a topic (any type)");
  echo->add_option("topic", *topic, "topic name")->required();
  add_live_options(*echo, *echo_o, "wait up to S seconds for a writer (default 10)");
  echo->add_option("--count", *count, "stop after N samples (default: never)");
  CLI::App* hz = app.add_subcommand("hz", "rate and inter-arrival statistics of a topic");
  hz->add_option("topic", *topic, "topic name")->required();
  add_live_options(*hz, *hz_o, "wait up to S seconds for a writer (default 10)");
  hz->add_option("--window", *window, "statistics over the last S seconds (default 5)")
      ->check(positive());
  hz->add_option("--duration", *duration, "stop after S seconds (default: never)")
      ->check(non_negative());
  return [=]() -> int {
    if (*list) return run_list(*list_o);
    if (*echo) return run_echo(*echo_o, *topic, *count);
    return run_hz(*hz_o, *topic, *window, *duration);
  };
}

}  // namespace armstack::cli
