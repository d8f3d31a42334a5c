// bench_record: how fast the Recorder (libs/recording) records, against a
// minimal raw Cyclone reader measured in the same run.
//
// For each payload size (64 B, 1 KiB, 16 KiB of sequence<octet> in an
// armstack::BenchPayload with a Stamp), this executable forks itself as a
// publisher (`--publish DOMAIN SIZE SECONDS`, hidden) that writes as fast as
// it can for SECONDS on bench/record: reliable, keep-all, so a slow reader
// slows the writer down instead of losing samples; the throughput is then
// the reader's. Two phases per size, each with a fresh publisher:
//   raw       a reader with the same QoS whose listener takes with
//             dds_takecdr, reads stamp.seq (gaps = loss) and releases
//   recorder  a Recorder writing bench-logs/record_<size>.mcap (zstd chunks)
// Rate = samples / (last - first reception); MB/s counts the serialized
// sample; CPU % = this process's user+system time / wall time of the phase;
// ratio = recorder samples/s / raw samples/s. The phases alternate (raw,
// recorder, raw, …) --repeats times per size and the medians are compared:
// on a shared 2-core machine one raw phase alone varies by 3x.
//
// Replay timing: a forked publisher (`--publish-paced DOMAIN SECONDS`) sends
// one 64 B sample per millisecond, sleeping to absolute times, while a
// Recorder records it; a forked replayer (`--replay FILE DOMAIN`, the
// Replayer of libs/replay) then republishes the file into another domain and
// a raw reader here timestamps each arrival. Error per consecutive pair of
// samples = |arrival interval - recorded interval|. The peer, from the same
// recording: |recorded interval - source-timestamp interval|, how much DDS
// delivery from a live publisher to the recorder itself varies the spacing
// on this machine (the replay adds its own sleeping on top).
//
// Usage: bench_record [--json] [--seconds S] [--repeats N] [--domain D]
//                     [--replay-seconds S] [--replay-spin-us N] [--sizes B,B,...]
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "armstack/bench/support.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/recording/endpoint.hpp"
#include "armstack/recording/recorder.hpp"
#include "armstack/replay/replayer.hpp"
#include "armstack/runtime/domain_claim.hpp"
#include "bench.h"

namespace {

using namespace std::chrono_literals;
constexpr const char* kTopic = "bench/record";
constexpr const char* kPacedTopic = "bench/paced";

dds_qos_t* bench_qos() {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  return q;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

bool wait_matched(dds_entity_t writer) {
  (void)dds_set_status_mask(writer, DDS_PUBLICATION_MATCHED_STATUS);
  const auto wait_end = std::chrono::steady_clock::now() + 20s;
  for (;;) {
    dds_publication_matched_status_t st{};
    (void)dds_get_publication_matched_status(writer, &st);
    if (st.current_count > 0) break;
    if (std::chrono::steady_clock::now() > wait_end) return false;
    std::this_thread::sleep_for(1ms);
  }
  std::this_thread::sleep_for(100ms);  // let discovery settle both ways
  return true;
}

int publish(uint32_t domain, uint32_t size, double seconds) {
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  const dds_entity_t topic =
      dds_create_topic(participant.handle(), &armstack_BenchPayload_desc, kTopic, nullptr, nullptr);
  dds_qos_t* q = bench_qos();
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  if (writer < 0) return 1;
  if (!wait_matched(writer)) return 2;
  std::vector<uint8_t> bytes(size, 0x5a);
  armstack_BenchPayload sample{};
  sample.data._buffer = bytes.data();
  sample.data._length = size;
  sample.data._maximum = size;
  sample.data._release = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  uint64_t seq = 0;
  while (std::chrono::steady_clock::now() < end) {
    for (int i = 0; i < 64; ++i) {
      sample.stamp.seq = ++seq;
      sample.stamp.source_time_ns = dds_time();
      if (dds_write(writer, &sample) != DDS_RETCODE_OK) return 3;
    }
  }
  (void)dds_wait_for_acks(writer, DDS_SECS(30));
  return 0;
}

// One sample per millisecond at absolute times, like the stack's 1 kHz streams.
int publish_paced(uint32_t domain, double seconds) {
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  const dds_entity_t topic = dds_create_topic(participant.handle(), &armstack_BenchPayload_desc,
                                              kPacedTopic, nullptr, nullptr);
  dds_qos_t* q = bench_qos();
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  if (writer < 0) return 1;
  if (!wait_matched(writer)) return 2;
  std::vector<uint8_t> bytes(64, 0x5a);
  armstack_BenchPayload sample{};
  sample.data._buffer = bytes.data();
  sample.data._length = sample.data._maximum = static_cast<uint32_t>(bytes.size());
  sample.data._release = false;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  const auto count = static_cast<uint64_t>(seconds * 1000);
  for (uint64_t seq = 1; seq <= count; ++seq) {
    next.tv_nsec += 1'000'000;
    if (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    sample.stamp.seq = seq;
    sample.stamp.source_time_ns = dds_time();
    if (dds_write(writer, &sample) != DDS_RETCODE_OK) return 3;
  }
  (void)dds_wait_for_acks(writer, DDS_SECS(10));
  return 0;
}

int replay(const std::string& file, uint32_t domain, long spin_us) {
  armstack::replay::ReplayOptions o;
  o.file = file;
  o.domain = domain;
  if (spin_us >= 0) o.spin = std::chrono::microseconds(spin_us);
  o.wait_for_readers = std::chrono::seconds(10);
  armstack::replay::Replayer replayer(o);
  return replayer.run() > 0 ? 0 : 1;
}

pid_t spawn(const char* self, std::vector<std::string> args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(self)};
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(self, argv.data());
    _exit(127);
  }
  return pid;
}

pid_t spawn_publisher(const char* self, uint32_t domain, uint32_t size, double seconds) {
  return spawn(
      self, {"--publish", std::to_string(domain), std::to_string(size), std::to_string(seconds)});
}

int wait_child(pid_t pid) {
  int status = 0;
  (void)waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Result {
  uint64_t samples = 0;
  uint64_t lost = 0;
  uint64_t queue_dropped = 0;  // recorder only: part of lost
  uint64_t bytes = 0;
  double seconds = 0;
  double cpu_percent = 0;
  [[nodiscard]] double rate() const {
    return seconds > 0 ? static_cast<double>(samples) / seconds : 0;
  }
  [[nodiscard]] double mbps() const {
    return seconds > 0 ? static_cast<double>(bytes) / seconds / 1e6 : 0;
  }
};

// Takes all `reader` has; per valid sample fn(stamp.seq if readable, its
// serialized size, the time of the take). What both bench readers share.
template <class F>
void take_stamped(dds_entity_t reader, F&& fn) {
  ddsi_serdata* data[64];
  dds_sample_info_t infos[64];
  dds_return_t n;
  while ((n = dds_takecdr(reader, data, 64, infos, DDS_ANY_STATE)) > 0) {
    const int64_t now = dds_time();
    for (dds_return_t i = 0; i < n; ++i) {
      if (infos[i].valid_data) {
        uint8_t prefix[armstack::recording::kSeqPrefixBytes];
        const uint32_t size = ddsi_serdata_size(data[i]);
        const size_t len = std::min<size_t>(size, sizeof prefix);
        ddsi_serdata_to_ser(data[i], 0, len, prefix);
        fn(armstack::recording::read_seq({prefix, len}, {}), size, now);
      }
      ddsi_serdata_unref(data[i]);
    }
  }
}

struct RawReader {
  std::atomic<uint64_t> samples{0}, bytes{0}, lost{0};
  uint64_t last_seq = 0;
  int64_t first = 0, last = 0;
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<RawReader*>(arg);
    take_stamped(reader, [self](std::optional<uint64_t> seq, uint32_t size, int64_t now) {
      if (seq) {
        if (self->last_seq != 0 && *seq > self->last_seq + 1) {
          self->lost += *seq - self->last_seq - 1;
        }
        self->last_seq = *seq;
      }
      if (self->first == 0) self->first = now;
      self->last = now;
      self->bytes += size;
      ++self->samples;
    });
  }
};

Result run_raw(const char* self, uint32_t domain, uint32_t size, double seconds) {
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  const dds_entity_t topic =
      dds_create_topic(participant.handle(), &armstack_BenchPayload_desc, kTopic, nullptr, nullptr);
  RawReader raw;
  dds_qos_t* q = bench_qos();
  dds_listener_t* l = dds_create_listener(&raw);
  dds_lset_data_available(l, &RawReader::on_data);
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const dds_entity_t reader = dds_create_reader(participant.handle(), topic, q, l);
  dds_delete_listener(l);
  dds_delete_qos(q);
  const pid_t pub = spawn_publisher(self, domain, size, seconds);
  wait_child(pub);
  std::this_thread::sleep_for(100ms);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Result r;
  r.cpu_percent = 100.0 * (cpu_seconds() - cpu0) / wall;
  (void)dds_delete(reader);
  r.samples = raw.samples;
  r.bytes = raw.bytes;
  r.lost = raw.lost;
  r.seconds = static_cast<double>(raw.last - raw.first) * 1e-9;
  return r;
}

Result run_recorder(const char* self, uint32_t domain, uint32_t size, double seconds,
                    const std::string& file) {
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  armstack::recording::RecorderOptions o;
  o.output = file;
  o.include = kTopic;
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  Result r;
  {
    armstack::recording::Recorder recorder(participant, o);
    const pid_t pub = spawn_publisher(self, domain, size, seconds);
    wait_child(pub);
    recorder.stop();  // drains the queue and closes the file
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu_percent = 100.0 * (cpu_seconds() - cpu0) / wall;
    const auto losses = recorder.losses();
    r.lost = losses.total();
    r.queue_dropped = losses.queue_dropped();
    r.samples = recorder.stats().written;
  }
  const armstack::log::McapReader reader(file);
  const auto& st = reader.statistics();
  r.seconds = static_cast<double>(st.message_end_time - st.message_start_time) * 1e-9;
  r.bytes = r.samples * (static_cast<uint64_t>(size) + 24);  // header + stamp + length
  return r;
}

using armstack::bench::percentile;  // NaN (JSON null) for no samples

nlohmann::ordered_json error_json(const std::vector<double>& errors_us) {
  return {{"intervals", errors_us.size()},
          {"p50_us", percentile(errors_us, 0.5)},
          {"p99_us", percentile(errors_us, 0.99)},
          {"max_us", percentile(errors_us, 1.0)}};
}

// Arrival time of each seq on kPacedTopic.
struct ArrivalReader {
  std::mutex mutex;
  std::map<uint64_t, int64_t> arrivals;
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<ArrivalReader*>(arg);
    take_stamped(reader, [self](std::optional<uint64_t> seq, uint32_t, int64_t now) {
      if (!seq) return;
      std::lock_guard lock(self->mutex);
      self->arrivals.emplace(*seq, now);
    });
  }
};

nlohmann::ordered_json run_replay_timing(const char* self, uint32_t domain, double seconds,
                                         long spin_us, const std::string& file) {
  {
    armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
    armstack::recording::RecorderOptions o;
    o.output = file;
    o.include = kPacedTopic;
    armstack::recording::Recorder recorder(participant, o);
    wait_child(spawn(self, {"--publish-paced", std::to_string(domain), std::to_string(seconds)}));
    recorder.stop();
  }
  // Recorded log time of each seq.
  struct Times {
    uint64_t log_time, publish_time;
  };
  std::map<uint64_t, Times> recorded;
  armstack::log::McapReader log(file);
  log.for_each_message([&](const armstack::log::MessageView& m) {
    const auto* p = reinterpret_cast<const uint8_t*>(m.data.data());
    if (auto seq = armstack::recording::read_seq({p, m.data.size()}, {})) {
      recorded.emplace(*seq, Times{m.log_time, m.publish_time});
    }
  });

  const uint32_t target = domain + 1;
  ArrivalReader rx;
  {
    armstack::dds::Participant participant(armstack::dds::DomainOptions{target, {}});
    const dds_entity_t topic = dds_create_topic(participant.handle(), &armstack_BenchPayload_desc,
                                                kPacedTopic, nullptr, nullptr);
    dds_qos_t* q = bench_qos();
    dds_listener_t* l = dds_create_listener(&rx);
    dds_lset_data_available(l, &ArrivalReader::on_data);
    const dds_entity_t reader = dds_create_reader(participant.handle(), topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    wait_child(spawn(self, {"--replay", file, std::to_string(target), std::to_string(spin_us)}));
    std::this_thread::sleep_for(100ms);
    (void)dds_delete(reader);
  }

  std::vector<double> source_us, replay_us;
  for (auto it = recorded.begin(); it != recorded.end(); ++it) {
    const auto next = std::next(it);
    if (next == recorded.end() || next->first != it->first + 1) continue;
    const double recorded_ns = static_cast<double>(next->second.log_time - it->second.log_time);
    const double published_ns =
        static_cast<double>(next->second.publish_time - it->second.publish_time);
    source_us.push_back(std::abs(recorded_ns - published_ns) * 1e-3);
    std::lock_guard lock(rx.mutex);
    const auto a = rx.arrivals.find(it->first), b = rx.arrivals.find(next->first);
    if (a == rx.arrivals.end() || b == rx.arrivals.end()) continue;
    replay_us.push_back(std::abs(static_cast<double>(b->second - a->second) - recorded_ns) * 1e-3);
  }
  nlohmann::ordered_json out;
  out["spin_us"] = spin_us >= 0 ? spin_us
                                : std::chrono::duration_cast<std::chrono::microseconds>(
                                      armstack::replay::ReplayOptions{}.spin)
                                      .count();
  out["recorded"] = recorded.size();
  out["replayed_received"] = rx.arrivals.size();
  out["replay_error"] = error_json(replay_us);
  out["source_pacing_error"] = error_json(source_us);
  const double source_p99 = percentile(source_us, 0.99);
  out["p99_ratio_to_source"] = source_p99 > 0 ? percentile(replay_us, 0.99) / source_p99 : 0;
  out["goal_met"] = !replay_us.empty() && rx.arrivals.size() == recorded.size() &&
                    percentile(replay_us, 0.99) < 200;
  return out;
}

nlohmann::ordered_json to_json(const Result& r) {
  return {{"samples", r.samples}, {"samples_per_s", r.rate()},
          {"mb_per_s", r.mbps()}, {"cpu_percent", r.cpu_percent},
          {"lost", r.lost},       {"seconds", r.seconds}};
}

}  // namespace

static int run(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--publish-paced") == 0) {
    return publish_paced(static_cast<uint32_t>(std::stoul(argv[2])), std::stod(argv[3]));
  }
  if (argc == 5 && std::strcmp(argv[1], "--replay") == 0) {
    return replay(argv[2], static_cast<uint32_t>(std::stoul(argv[3])), std::stol(argv[4]));
  }
  if (argc == 5 && std::strcmp(argv[1], "--publish") == 0) {
    return publish(static_cast<uint32_t>(std::stoul(argv[2])),
                   static_cast<uint32_t>(std::stoul(argv[3])), std::stod(argv[4]));
  }
  bool json = false;
  double seconds = 3.0;
  int repeats = 3;
  std::optional<uint32_t> domain_option;
  double replay_seconds = 5.0;
  long replay_spin_us = -1;  // the Replayer's default
  std::vector<uint32_t> sizes_to_run{64u, 1024u, 16384u};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--seconds" && i + 1 < argc) {
      seconds = std::stod(argv[++i]);
    } else if (a == "--repeats" && i + 1 < argc) {
      repeats = std::max(1, std::stoi(argv[++i]));
    } else if (a == "--domain" && i + 1 < argc) {
      domain_option = static_cast<uint32_t>(std::stoul(argv[++i]));
    } else if (a == "--replay-seconds" && i + 1 < argc) {
      replay_seconds = std::stod(argv[++i]);
    } else if (a == "--sizes" && i + 1 < argc) {
      sizes_to_run.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) {
        sizes_to_run.push_back(static_cast<uint32_t>(std::stoul(item)));
      }
    } else if (a == "--replay-spin-us" && i + 1 < argc) {
      replay_spin_us = std::stol(argv[++i]);
    } else {
      std::cerr << "usage: bench_record [--json] [--seconds S] [--repeats N] [--domain D] "
                   "[--replay-seconds S] [--replay-spin-us N] [--sizes 64,1024,16384]\n";
      return 2;
    }
  }
  // Two domains (recording, and replay into a fresh one), claimed like the
  // tests' so no test run shares them.
  armstack::runtime::DomainClaim claim, replay_claim;
  uint32_t domain = 0;
  if (domain_option) {
    domain = *domain_option;
  } else {
    for (domain = 180; domain < 229; domain += 2) {
      if (claim.try_claim(domain) && replay_claim.try_claim(domain + 1)) break;
    }
    if (domain >= 229) {
      std::cerr << "bench_record: no two free DDS domains in 180..229; pass --domain D (uses D "
                   "and D+1)\n";
      return 2;
    }
  }
  const std::filesystem::path dir = std::filesystem::path(ARMSTACK_BINARY_DIR) / "bench-logs";
  std::filesystem::create_directories(dir);
  nlohmann::ordered_json out;
  out["benchmark"] = "record";
  out["seconds_per_phase"] = seconds;
  out["repeats"] = repeats;
  nlohmann::ordered_json sizes = nlohmann::ordered_json::array();
  bool ok = true;
  for (uint32_t size : sizes_to_run) {
    std::vector<Result> raws, recs;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (int k = 0; k < repeats; ++k) {
      raws.push_back(run_raw(argv[0], domain, size, seconds));
      recs.push_back(run_recorder(argv[0], domain, size, seconds,
                                  (dir / ("record_" + std::to_string(size) + ".mcap")).string()));
      runs.push_back({{"raw", to_json(raws.back())}, {"recorder", to_json(recs.back())}});
    }
    // The run with the median rate of each; losses summed over all runs.
    const auto median = [](std::vector<Result> v) {
      std::sort(v.begin(), v.end(),
                [](const Result& a, const Result& b) { return a.rate() < b.rate(); });
      return v[v.size() / 2];
    };
    const Result raw = median(raws);
    Result rec = median(recs);
    rec.lost = 0;
    for (const Result& r : recs) rec.lost += r.lost;
    const double ratio = raw.rate() > 0 ? rec.rate() / raw.rate() : 0;
    nlohmann::ordered_json s;
    s["payload_bytes"] = size;
    s["raw"] = to_json(raw);
    s["recorder"] = to_json(rec);
    s["runs"] = runs;
    s["ratio_to_raw"] = ratio;
    s["goal_met"] = ratio >= 0.9 && rec.lost == 0;
    ok = ok && s["goal_met"].get<bool>();
    sizes.push_back(s);
    if (!json) {
      std::printf(
          "%6u B  raw %9.0f/s %8.1f MB/s cpu %5.1f%% lost %llu | recorder %9.0f/s %8.1f MB/s "
          "cpu %5.1f%% lost %llu | ratio %.3f\n",
          size, raw.rate(), raw.mbps(), raw.cpu_percent, static_cast<unsigned long long>(raw.lost),
          rec.rate(), rec.mbps(), rec.cpu_percent, static_cast<unsigned long long>(rec.lost),
          ratio);
    }
  }
  out["sizes"] = sizes;
  out["replay_timing"] = run_replay_timing(argv[0], domain, replay_seconds, replay_spin_us,
                                           (dir / "replay_timing.mcap").string());
  ok = ok && out["replay_timing"]["goal_met"].get<bool>();
  if (!json) {
    const auto& t = out["replay_timing"];
    std::printf(
        "replay timing (%s intervals): error p50 %.1f us p99 %.1f us max %.1f us | source pacing "
        "p99 %.1f us | %s of %s received\n",
        t["replay_error"]["intervals"].dump().c_str(), t["replay_error"]["p50_us"].get<double>(),
        t["replay_error"]["p99_us"].get<double>(), t["replay_error"]["max_us"].get<double>(),
        t["source_pacing_error"]["p99_us"].get<double>(), t["replayed_received"].dump().c_str(),
        t["recorded"].dump().c_str());
  }
  out["goal_met"] = ok;
  if (json) std::cout << out.dump() << "\n";
  return 0;
}

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_record: " << e.what() << "\n";
    return 2;
  }
}
