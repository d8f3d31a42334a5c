// bench_foxglove: what the Foxglove bridge (services/foxglove) costs a live
// view, against its peer in the same run: a direct DDS reader of the same
// samples in the same process.
//
// A forked writer process sends joint states as the motor driver does (3
// joints each millisecond) for --seconds, then as fast as it can for
// --burst-seconds. This process reads them twice: a direct Cyclone reader,
// and a Foxglove WebSocket client (websocketpp) through a bridge in this
// process; both stamp each arrival. Latency is arrival minus source
// timestamp, one clock. Reported per phase: delivered share, rate, latency
// percentiles of both, the ratios bridge/direct and the latency the bridge
// adds (bridge minus direct at p50 and p99).
//
// Usage: bench_foxglove [--json] [--seconds S] [--burst-seconds S]
#include <atomic>
#include <cstdio>
#include <thread>

#include "armstack/bench/support.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/services/foxglove_bridge.hpp"
#include "ws_probe.hpp"

namespace {

using namespace armstack;
using bench::Json;
using bench::number;
using bench::percentile;

// The writer's phases, told apart by the source timestamp: the writer
// sends the start of each phase's window first (kPhaseMarkers).
enum Phase : int { kWarmup = 0, kSteady = 1, kBurst = 2 };

struct Arrivals {
  std::mutex mutex;
  std::vector<double> latency_us;
  int64_t first_ns = 0;
  int64_t last_ns = 0;
  void add(int64_t source_ns) {
    const int64_t now = dds_time();
    std::lock_guard lock(mutex);
    if (first_ns == 0) first_ns = now;
    last_ns = now;
    latency_us.push_back(bench::us(now - source_ns));
  }
  Json summary(uint64_t written) {
    std::lock_guard lock(mutex);
    const double span = static_cast<double>(last_ns - first_ns) * 1e-9;
    return Json{
        {"received", latency_us.size()},
        {"delivered", number(static_cast<double>(latency_us.size()) /
                                 static_cast<double>(std::max<uint64_t>(written, 1)),
                             1e4)},
        {"rate_per_s", number(span > 0 ? static_cast<double>(latency_us.size()) / span : 0, 1)},
        {"latency_p50_us", number(percentile(latency_us, 0.5))},
        {"latency_p99_us", number(percentile(latency_us, 0.99))},
        {"latency_max_us", number(percentile(latency_us, 1.0))}};
  }
};

// Arrivals per phase, and what the writer wrote in each (from its
// sequence numbers, which the direct reader sees all of).
struct Phases {
  Arrivals arrivals[3];
  std::mutex mutex;
  uint64_t first_seq[3] = {UINT64_MAX, UINT64_MAX, UINT64_MAX};
  uint64_t last_seq[3] = {0, 0, 0};
  void seen(int phase, uint64_t seq) {
    std::lock_guard lock(mutex);
    first_seq[phase] = std::min(first_seq[phase], seq);
    last_seq[phase] = std::max(last_seq[phase], seq);
  }
  uint64_t written(int phase) {
    std::lock_guard lock(mutex);
    return first_seq[phase] == UINT64_MAX ? 0 : last_seq[phase] - first_seq[phase] + 1;
  }
};

// The phase a sample belongs to: the writer puts it in `velocity`.
int phase_of(const armstack_JointState& s) {
  return std::clamp(static_cast<int>(s.velocity), 0, 2);
}

struct DirectReader {
  static void on_data(dds_entity_t reader, void* arg) {
    auto* p = static_cast<Phases*>(arg);
    void* samples[64] = {};
    dds_sample_info_t infos[64];
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, 64, 64);
      if (n <= 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto& s = *static_cast<const armstack_JointState*>(samples[i]);
        p->arrivals[phase_of(s)].add(infos[i].source_timestamp);
        p->seen(phase_of(s), s.stamp.seq);
      }
      (void)dds_return_loan(reader, samples, n);
    }
  }
};

// Writes `per_tick` joint states every `period` (0: as fast as it can) for
// `seconds`; returns the count.
uint64_t write_joint_states(dds::Writer<armstack_JointState>& writer,
                            std::chrono::microseconds period, double seconds, uint32_t per_tick,
                            Phase phase) {
  armstack_JointState s{};
  s.velocity = phase;
  uint64_t written = 0;
  const auto start = std::chrono::steady_clock::now();
  const auto end = start + std::chrono::duration<double>(seconds);
  auto next = start;
  while (std::chrono::steady_clock::now() < end) {
    for (uint32_t j = 0; j < per_tick; ++j) {
      s.joint = j;
      s.position_rad = static_cast<double>(written) * 1e-6;
      writer.write(s);
      ++written;
    }
    if (period.count() > 0) {
      next += period;
      std::this_thread::sleep_until(next);
    }
  }
  return written;
}

Json compare(Json direct, Json bridge) {
  Json r{{"direct_dds_reader", direct}, {"bridge_ws_client", bridge}};
  const auto ratio = [&](const char* key) -> Json {
    if (direct[key].is_null() || bridge[key].is_null() || direct[key].get<double>() == 0) {
      return nullptr;
    }
    return number(bridge[key].get<double>() / direct[key].get<double>(), 1000);
  };
  r["ratio_latency_p50"] = ratio("latency_p50_us");
  r["ratio_latency_p99"] = ratio("latency_p99_us");
  r["ratio_rate"] = ratio("rate_per_s");
  r["ratio_delivered"] = ratio("delivered");
  const auto added = [&](const char* key) -> Json {
    if (direct[key].is_null() || bridge[key].is_null()) return nullptr;
    return number(bridge[key].get<double>() - direct[key].get<double>());
  };
  r["added_latency_p50_us"] = added("latency_p50_us");
  r["added_latency_p99_us"] = added("latency_p99_us");
  return r;
}

}  // namespace

// The writer process: warm-up samples until both readers of this process
// matched, then the steady and burst phases; exits 0 when done.
int run_writer(uint32_t domain, double seconds, double burst_seconds) {
  using namespace std::chrono_literals;
  dds::Participant participant(dds::DomainOptions{domain, {}});
  dds::Writer<armstack_JointState> writer(participant, "bench/joint_state", dds::profile("state"));
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (writer.matched() < 2 && std::chrono::steady_clock::now() < deadline) {
    (void)write_joint_states(writer, 10000us, 0.05, 3, kWarmup);
  }
  if (writer.matched() < 2) return 1;
  (void)write_joint_states(writer, 10000us, 0.5, 3, kWarmup);
  (void)write_joint_states(writer, 1000us, seconds, 3, kSteady);
  std::this_thread::sleep_for(500ms);
  (void)write_joint_states(writer, 0us, burst_seconds, 3, kBurst);
  std::this_thread::sleep_for(1s);  // reliable: the last ones are acknowledged
  return 0;
}

int run(int argc, char** argv) {
  using namespace std::chrono_literals;
  bench::program_name() = "bench_foxglove";
  bool json = false;
  double seconds = 5;
  double burst_seconds = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (a == "--burst-seconds" && i + 1 < argc) {
      burst_seconds = std::stod(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: bench_foxglove [--json] [--seconds S] [--burst-seconds S]\n");
      return 2;
    }
  }
  runtime::DomainClaim claim = runtime::DomainClaim::first_free(150, 229);
  const uint32_t domain = *claim.id();
  // Forked before any DDS state exists in this process.
  const pid_t pid = ::fork();
  if (pid < 0) {
    std::perror("bench_foxglove: fork");
    return 1;
  }
  if (pid == 0) ::_exit(run_writer(domain, seconds, burst_seconds));
  bench::Child writer_process(pid, "writer", 5s);

  dds::Participant participant(dds::DomainOptions{domain, {}});
  Phases direct;
  Phases bridged;
  dds::QosProfile deep = dds::profile("state");
  deep.history_depth = 1000;  // per joint: the burst must not overwrite
  dds::Topic<armstack_JointState> topic(participant, "bench/joint_state");
  const dds::Qos qos(deep, dds::EndpointKind::reader);
  dds_listener_t* listener = dds_create_listener(&direct);
  dds_lset_data_available(listener, &DirectReader::on_data);
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), topic.handle(), qos.get(), listener);
  dds_delete_listener(listener);
  if (reader < 0) {
    std::fprintf(stderr, "bench_foxglove: cannot create the direct reader\n");
    return 1;
  }
  services::FoxgloveBridgeOptions options;
  options.port = 0;
  options.topics = "bench/.*";
  services::FoxgloveBridge bridge(participant, options, [](int level, const std::string& text) {
    if (level > 0) std::fprintf(stderr, "bench_foxglove: bridge: %s\n", text.c_str());
  });
  // The bytes unchanged: XCDR1 after a 4-byte header, aligned from its end,
  // so velocity (the phase) is at 36. What was written is counted from the
  // direct reader's sequence numbers alone.
  bench::WsProbe probe(bridge.url(), "bench/joint_state",
                       [&](uint64_t t, const uint8_t* data, size_t size) {
                         if (size < 44) return;
                         double phase = 0;
                         std::memcpy(&phase, data + 36, sizeof phase);
                         const int p = std::clamp(static_cast<int>(phase), 0, 2);
                         bridged.arrivals[p].add(static_cast<int64_t>(t));
                       });
  const auto exit_code = [&] {
    const auto deadline = std::chrono::steady_clock::now() + 60s +
                          std::chrono::duration<double>(seconds + burst_seconds);
    while (!writer_process.poll() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(50ms);
    }
    return writer_process.poll();
  }();
  if (!exit_code || *exit_code != 0) {
    std::fprintf(stderr, "bench_foxglove: the writer %s\n",
                 exit_code ? "never saw both readers" : "did not finish in time");
    return 1;
  }
  std::this_thread::sleep_for(500ms);  // the last messages through the bridge
  const auto stats = bridge.stats();
  bridge.stop();
  (void)dds_delete(reader);

  Json out;
  out["benchmark"] = "foxglove";
  out["seconds"] = seconds;
  out["burst_seconds"] = burst_seconds;
  for (const auto& [name, phase] :
       {std::pair{"joint_states_1khz", kSteady}, std::pair{"burst", kBurst}}) {
    const uint64_t written = direct.written(phase);
    out[name] =
        compare(direct.arrivals[phase].summary(written), bridged.arrivals[phase].summary(written));
    out[name]["written"] = written;
  }
  out["bridge_dropped_for_slow_clients"] = stats.dropped;
  out["bridge_queued"] = stats.queued;
  if (json) {
    std::cout << out.dump() << "\n";
    return 0;
  }
  for (const char* phase : {"joint_states_1khz", "burst"}) {
    const Json& p = out[phase];
    const Json& d = p["direct_dds_reader"];
    const Json& b = p["bridge_ws_client"];
    std::printf(
        "%-17s written %7llu | direct %7.0f/s p50 %7.1f us p99 %8.1f us | bridge %7.0f/s "
        "(%.4f delivered) p50 %7.1f us p99 %8.1f us | added p50 %7.1f us p99 %8.1f us\n",
        phase, static_cast<unsigned long long>(p["written"].get<uint64_t>()),
        d["rate_per_s"].get<double>(), d["latency_p50_us"].get<double>(),
        d["latency_p99_us"].get<double>(), b["rate_per_s"].get<double>(),
        b["delivered"].get<double>(), b["latency_p50_us"].get<double>(),
        b["latency_p99_us"].get<double>(), p["added_latency_p50_us"].get<double>(),
        p["added_latency_p99_us"].get<double>());
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_foxglove: %s\n", e.what());
    return 1;
  }
}
