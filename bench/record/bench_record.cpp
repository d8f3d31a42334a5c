// bench_record: how fast the Recorder (libs/recording) records, against a
// minimal raw Cyclone reader measured in the same run.
//
// For each payload size (64 B, 1 KiB, 16 KiB of sequence<octet> in an
// armstack_bench::BenchPayload with a SampleStamp), this executable forks itself as a
// publisher (`--publish DOMAIN SIZE SECONDS`, hidden) that writes as fast as
// it can for SECONDS on bench/record: reliable, keep-all, so a slow reader
// slows the writer down instead of losing samples; the throughput is then
// the reader's. Two phases per size, each with a fresh publisher:
//   raw       a reader with the same QoS whose listener takes with
//             dds_takecdr, reads stamp.seq (gaps = loss) and releases
//   recorder  a Recorder writing bench-logs/record_<size>_<compression>.mcap, once per
//             chunk compression (zstd, lz4, none)
// Rate = samples / (last - first reception); MB/s counts the serialized
// sample; CPU % = this process's user+system time / wall time of the phase;
// CPU per sample = this process's and the publisher's CPU time / samples
// received (the two share two cores, so the rates follow it);
// ratio = recorder samples/s / raw samples/s. The phases alternate (raw,
// recorder, raw, …) --repeats times per size and the medians are compared:
// on a shared 2-core machine one raw phase alone varies by 3x.
//
// Replay timing: a forked publisher (`--publish-paced DOMAIN SECONDS`) sends
// one 64 B sample per millisecond, sleeping to absolute times, while a
// Recorder records it; a forked replayer (`--replay FILE DOMAIN SPIN_US OUT`,
// the Replayer of libs/replay) then republishes the file into another domain
// and a raw reader here timestamps each arrival, --replay-repeats times for
// each --replay-spin-us value (default 0, the Replayer's default of sleeping
// only, 20, 50 and 100). Error per consecutive pair of samples = |arrival interval -
// recorded interval|; the replayer's CPU time and its own account of how late
// it sent each message (Replayer::timing, written to OUT) are reported per
// spin. The peer, live delivery: before each round of replays the paced
// publisher runs again straight to a raw reader here in the replays' domain,
// error = |arrival interval - 1 ms| (the interval it means to keep, as the
// replay means the recorded one; both pay their publisher's wake-ups and the
// delivery), and, DDS alone, |arrival interval - source timestamp interval|.
// Goal: replay error p99 <= 1.5 x live delivery p99 (medians over the
// rounds), met by the first --replay-spin-us setting that reaches it. Also
// reported: |recorded interval - source interval| at the recorder itself.
//
// Usage: bench_record [--json] [--seconds S] [--repeats N] [--domain D]
//                     [--replay-seconds S] [--replay-spin-us N,N,...]
//                     [--replay-repeats N] [--sizes B,B,...] [--compressions zstd,lz4,none]
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <sys/prctl.h>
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
#include <fstream>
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
#include "armstack/log/mcap_writer.hpp"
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
  const dds_entity_t topic = dds_create_topic(
      participant.handle(), &armstack_bench_BenchPayload_desc, kTopic, nullptr, nullptr);
  dds_qos_t* q = bench_qos();
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  if (writer < 0) return 1;
  if (!wait_matched(writer)) return 2;
  // Payloads like a sensor's: doubles of a signal that changes from sample
  // to sample (compression gains a little, as on real data; a constant
  // payload compressed to nothing and measured no compressor at all). 64
  // of them, made once, written in turn.
  constexpr int kPayloads = 64;
  std::vector<std::vector<uint8_t>> payloads(kPayloads, std::vector<uint8_t>(size));
  for (int k = 0; k < kPayloads; ++k) {
    for (uint32_t b = 0; b + sizeof(double) <= size; b += sizeof(double)) {
      const double v = std::sin(0.01 * k + 0.37 * b) * (1.0 + 1e-3 * k);
      std::memcpy(payloads[k].data() + b, &v, sizeof v);
    }
  }
  armstack_bench_BenchPayload sample{};
  sample.data._length = size;
  sample.data._maximum = size;
  sample.data._release = false;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  uint64_t seq = 0;
  while (std::chrono::steady_clock::now() < end) {
    for (int i = 0; i < 64; ++i) {
      sample.data._buffer = payloads[i % kPayloads].data();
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
  const dds_entity_t topic = dds_create_topic(
      participant.handle(), &armstack_bench_BenchPayload_desc, kPacedTopic, nullptr, nullptr);
  dds_qos_t* q = bench_qos();
  const dds_entity_t writer = dds_create_writer(participant.handle(), topic, q, nullptr);
  dds_delete_qos(q);
  if (writer < 0) return 1;
  if (!wait_matched(writer)) return 2;
  std::vector<uint8_t> bytes(64, 0x5a);
  armstack_bench_BenchPayload sample{};
  sample.data._buffer = bytes.data();
  sample.data._length = sample.data._maximum = static_cast<uint32_t>(bytes.size());
  sample.data._release = false;
  // Wakes on time, not up to the default 50 us of timer slack later: the
  // Replayer it is compared with does the same.
  (void)prctl(PR_SET_TIMERSLACK, 1, 0, 0, 0);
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

// Replays `file` and writes the Replayer's own timing (how late each message
// went out) to `timing_out` as JSON.
int replay(const std::string& file, uint32_t domain, long spin_us, const std::string& timing_out) {
  armstack::replay::ReplayOptions o;
  o.file = file;
  o.domain = domain;
  o.spin = std::chrono::microseconds(std::max(0L, spin_us));
  o.wait_for_readers = std::chrono::seconds(10);
  armstack::replay::Replayer replayer(o);
  const uint64_t published = replayer.run();
  const armstack::replay::ReplayTiming t = replayer.timing();
  std::ofstream(timing_out) << nlohmann::ordered_json{
      {"messages", t.messages},
      {"p50_us", t.late_p50_us},
      {"p99_us", t.late_p99_us},
      {"max_us", t.late_max_us}}.dump();
  return published > 0 ? 0 : 1;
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

struct ChildExit {
  int code = -1;
  double cpu_seconds = 0;  // the child's user + system time
};

ChildExit wait_child(pid_t pid) {
  int status = 0;
  rusage u{};
  ChildExit e;
  if (wait4(pid, &status, 0, &u) != pid) return e;
  e.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.cpu_seconds = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                  static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
  return e;
}

struct Result {
  uint64_t samples = 0;
  uint64_t lost = 0;
  uint64_t queue_dropped = 0;  // recorder only: part of lost
  uint64_t bytes = 0;
  double seconds = 0;
  double cpu_percent = 0;  // this (receiving) process, of one core
  double cpu_seconds = 0;  // this process, over the phase
  double publisher_cpu_seconds = 0;
  // Both processes' CPU time per received sample: with the publisher and
  // the receiver sharing two cores, the rates follow it.
  [[nodiscard]] double cpu_us_per_sample() const {
    return samples > 0 ? (cpu_seconds + publisher_cpu_seconds) / static_cast<double>(samples) * 1e6
                       : 0;
  }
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
        fn(armstack::recording::read_seq({prefix, len}, {}), size, now, infos[i].source_timestamp);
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
    take_stamped(reader, [self](std::optional<uint64_t> seq, uint32_t size, int64_t now, int64_t) {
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
  const dds_entity_t topic = dds_create_topic(
      participant.handle(), &armstack_bench_BenchPayload_desc, kTopic, nullptr, nullptr);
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
  const ChildExit publisher = wait_child(pub);
  std::this_thread::sleep_for(100ms);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  Result r;
  r.cpu_seconds = cpu_seconds() - cpu0;
  r.cpu_percent = 100.0 * r.cpu_seconds / wall;
  r.publisher_cpu_seconds = publisher.cpu_seconds;
  (void)dds_delete(reader);
  r.samples = raw.samples;
  r.bytes = raw.bytes;
  r.lost = raw.lost;
  r.seconds = static_cast<double>(raw.last - raw.first) * 1e-9;
  return r;
}

Result run_recorder(const char* self, uint32_t domain, uint32_t size, double seconds,
                    const std::string& file, armstack::log::Compression compression) {
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  armstack::recording::RecorderOptions o;
  o.output = file;
  o.writer.compression = compression;
  o.overwrite = true;  // one scratch file, rewritten per repeat
  o.include = kTopic;
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  Result r;
  {
    armstack::recording::Recorder recorder(participant, o);
    const pid_t pub = spawn_publisher(self, domain, size, seconds);
    const ChildExit publisher = wait_child(pub);
    recorder.stop();  // drains the queue and closes the file
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpu_seconds = cpu_seconds() - cpu0;
    r.cpu_percent = 100.0 * r.cpu_seconds / wall;
    r.publisher_cpu_seconds = publisher.cpu_seconds;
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

// Arrival time and source timestamp of each seq on kPacedTopic.
struct Arrival {
  int64_t at = 0, source = 0;
};

struct ArrivalReader {
  std::mutex mutex;
  std::map<uint64_t, Arrival> arrivals;
  static void on_data(dds_entity_t reader, void* arg) {
    auto* self = static_cast<ArrivalReader*>(arg);
    take_stamped(reader,
                 [self](std::optional<uint64_t> seq, uint32_t, int64_t now, int64_t source) {
                   if (!seq) return;
                   std::lock_guard lock(self->mutex);
                   self->arrivals.emplace(*seq, Arrival{now, source});
                 });
  }
  // A reader of kPacedTopic on `participant` feeding this.
  dds_entity_t attach(const armstack::dds::Participant& participant) {
    const dds_entity_t topic = dds_create_topic(
        participant.handle(), &armstack_bench_BenchPayload_desc, kPacedTopic, nullptr, nullptr);
    dds_qos_t* q = bench_qos();
    dds_listener_t* l = dds_create_listener(this);
    dds_lset_data_available(l, &ArrivalReader::on_data);
    const dds_entity_t reader = dds_create_reader(participant.handle(), topic, q, l);
    dds_delete_listener(l);
    dds_delete_qos(q);
    return reader;
  }
};

// Live publishing, the replay's peer: the paced 1 kHz publisher straight to
// a raw reader here. Per consecutive pair:
//   schedule  |arrival interval - 1 ms|, against the interval the publisher
//             means, as a replay's error is against the recorded one (the
//             goal's peer: both pay their publisher's wake-ups and delivery);
//   delivery  |arrival interval - source timestamp interval|, DDS alone.
struct LiveErrors {
  std::vector<double> schedule_us, delivery_us;
};

LiveErrors live_delivery_once(const char* self, uint32_t domain, double seconds) {
  ArrivalReader rx;
  std::map<uint64_t, Arrival> arrivals;
  {
    armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
    const dds_entity_t reader = rx.attach(participant);
    const ChildExit publisher = wait_child(
        spawn(self, {"--publish-paced", std::to_string(domain), std::to_string(seconds)}));
    if (publisher.code != 0) {
      throw std::runtime_error("the live 1 kHz publisher exited with " +
                               std::to_string(publisher.code) + " (the replay's peer)");
    }
    std::this_thread::sleep_for(100ms);
    (void)dds_delete(reader);  // waits for a listener still running
    std::lock_guard lock(rx.mutex);
    arrivals = std::move(rx.arrivals);
  }
  LiveErrors errors;
  for (auto it = arrivals.begin(); it != arrivals.end(); ++it) {
    const auto next = std::next(it);
    if (next == arrivals.end() || next->first != it->first + 1) continue;
    const double arrived = static_cast<double>(next->second.at - it->second.at);
    const double sent = static_cast<double>(next->second.source - it->second.source);
    errors.schedule_us.push_back(std::abs(arrived - 1e6) * 1e-3);
    errors.delivery_us.push_back(std::abs(arrived - sent) * 1e-3);
  }
  return errors;
}

// One replay of `file` into `domain` with `spin_us` of busy-waiting: the
// arrival time of each seq and the replayer's CPU time.
struct ReplayRun {
  std::map<uint64_t, Arrival> arrivals;
  int exit_code = -1;  // the replayer's
  // The whole child: start-up, the Replayer's counting pass, waiting for the
  // reader and the drain included, so a little more than publishing alone.
  double replayer_cpu_seconds = 0;
  std::optional<armstack::replay::ReplayTiming> replayer_lateness;  // the Replayer's own account
};

ReplayRun replay_once(const char* self, uint32_t domain, long spin_us, const std::string& file) {
  ArrivalReader rx;
  ReplayRun run;
  armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
  const dds_entity_t reader = rx.attach(participant);
  const std::string timing_file = file + ".timing.json";
  std::filesystem::remove(timing_file);
  const ChildExit replayer = wait_child(spawn(
      self, {"--replay", file, std::to_string(domain), std::to_string(spin_us), timing_file}));
  run.exit_code = replayer.code;
  run.replayer_cpu_seconds = replayer.cpu_seconds;
  if (std::ifstream in(timing_file); in) {
    const auto j = nlohmann::ordered_json::parse(in);
    run.replayer_lateness = armstack::replay::ReplayTiming{
        j.at("messages").get<uint64_t>(), j.at("p50_us").get<double>(),
        j.at("p99_us").get<double>(), j.at("max_us").get<double>()};
  }
  std::this_thread::sleep_for(100ms);
  (void)dds_delete(reader);  // waits for a listener still running
  std::lock_guard lock(rx.mutex);
  run.arrivals = std::move(rx.arrivals);
  return run;
}

// Records a 1 kHz publisher once, then replays the file `repeats` times with
// each of `spins_us` in turn (alternating, so drifts of the machine hit all).
nlohmann::ordered_json run_replay_timing(const char* self, uint32_t domain, double seconds,
                                         const std::vector<long>& spins_us, int repeats,
                                         const std::string& file) {
  {
    armstack::dds::Participant participant(armstack::dds::DomainOptions{domain, {}});
    armstack::recording::RecorderOptions o;
    o.output = file;
    o.overwrite = true;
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
  const double recorded_seconds = recorded.empty()
                                      ? 0
                                      : static_cast<double>(recorded.rbegin()->second.log_time -
                                                            recorded.begin()->second.log_time) *
                                            1e-9;
  // Consecutive recorded pairs: (seq, recorded interval in ns).
  std::vector<std::pair<uint64_t, double>> pairs;
  std::vector<double> source_us;
  for (auto it = recorded.begin(); it != recorded.end(); ++it) {
    const auto next = std::next(it);
    if (next == recorded.end() || next->first != it->first + 1) continue;
    const double recorded_ns = static_cast<double>(next->second.log_time - it->second.log_time);
    const double published_ns =
        static_cast<double>(next->second.publish_time - it->second.publish_time);
    source_us.push_back(std::abs(recorded_ns - published_ns) * 1e-3);
    pairs.emplace_back(it->first, recorded_ns);
  }

  struct SpinResult {
    std::vector<double> p50, p99, max, cpu_percent, late_p99;
    bool all_received = true;  // and every replay exited 0
  };
  std::map<long, SpinResult> by_spin;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  const uint32_t target = domain + 1;
  std::vector<double> live_p50, live_p99, delivery_p99;
  for (int k = 0; k < repeats; ++k) {
    // The peer, in the same domain right before this round of replays.
    const LiveErrors live_us = live_delivery_once(self, target, seconds);
    live_p50.push_back(percentile(live_us.schedule_us, 0.5));
    live_p99.push_back(percentile(live_us.schedule_us, 0.99));
    delivery_p99.push_back(percentile(live_us.delivery_us, 0.99));
    nlohmann::ordered_json live = error_json(live_us.schedule_us);
    live["live"] = true;
    live["delivery_only"] = error_json(live_us.delivery_us);
    runs.push_back(live);
    for (long spin : spins_us) {
      const ReplayRun run = replay_once(self, target, spin, file);
      std::vector<double> replay_us;
      for (const auto& [seq, recorded_ns] : pairs) {
        const auto a = run.arrivals.find(seq), b = run.arrivals.find(seq + 1);
        if (a == run.arrivals.end() || b == run.arrivals.end()) continue;
        replay_us.push_back(
            std::abs(static_cast<double>(b->second.at - a->second.at) - recorded_ns) * 1e-3);
      }
      const double cpu_percent =
          recorded_seconds > 0 ? 100.0 * run.replayer_cpu_seconds / recorded_seconds : 0;
      SpinResult& r = by_spin[spin];
      r.p50.push_back(percentile(replay_us, 0.5));
      r.p99.push_back(percentile(replay_us, 0.99));
      r.max.push_back(percentile(replay_us, 1.0));
      r.cpu_percent.push_back(cpu_percent);
      if (run.replayer_lateness) r.late_p99.push_back(run.replayer_lateness->late_p99_us);
      r.all_received =
          r.all_received && run.exit_code == 0 && run.arrivals.size() == recorded.size();
      nlohmann::ordered_json j = error_json(replay_us);
      j["spin_us"] = spin;
      j["received"] = run.arrivals.size();
      j["replayer_exit_code"] = run.exit_code;
      j["replayer_cpu_percent"] = cpu_percent;
      if (const auto& late = run.replayer_lateness) {
        j["replayer_late"] = {{"messages", late->messages},
                              {"p50_us", late->late_p50_us},
                              {"p99_us", late->late_p99_us},
                              {"max_us", late->late_max_us}};
      }
      runs.push_back(j);
    }
  }

  nlohmann::ordered_json out;
  out["recorded"] = recorded.size();
  out["recorded_seconds"] = recorded_seconds;
  out["source_pacing_error"] = error_json(source_us);
  // Over the rounds that measured something (a round without intervals is NaN).
  using armstack::bench::median;
  const double live = median(live_p99);
  out["live_delivery_error"] = {
      {"p50_us", median(live_p50)},
      {"p99_us", live},
      {"p99_us_of_each_run", live_p99},
      {"delivery_only_p99_us", median(delivery_p99)},
      {"method",
       "the paced 1 kHz publisher (1 ns timer slack, as the Replayer) straight to a raw reader, "
       "right before each round of replays; |arrival interval - 1 ms|; delivery_only: "
       "|arrival - source timestamp interval|"}};
  nlohmann::ordered_json spins = nlohmann::ordered_json::array();
  // Issue 18's goal: replay error p99 <= 1.5 x the live delivery p99 of the
  // same run, medians over the rounds; the first setting that meets it.
  std::optional<long> meets;
  for (long spin : spins_us) {
    const SpinResult& r = by_spin[spin];
    const double ratio = median(r.p99) / live;
    const bool met = r.all_received && std::isfinite(ratio) && ratio <= 1.5;
    if (met && !meets) meets = spin;
    spins.push_back({{"spin_us", spin},
                     {"ratio_to_live_p99", std::round(ratio * 1000) / 1000},
                     {"p50_us", median(r.p50)},
                     {"p99_us", median(r.p99)},
                     {"max_us", median(r.max)},
                     {"p99_us_of_each_run", r.p99},
                     {"replayer_cpu_percent", median(r.cpu_percent)},
                     {"replayer_late_p99_us", median(r.late_p99)},
                     {"all_received", r.all_received},
                     {"goal_met", met}});
  }
  out["by_spin"] = spins;  // medians over the runs
  out["runs"] = runs;
  out["goal"] = "replay error p99 <= 1.5 x live delivery p99, same run";
  out["goal_met_with_spin_us"] = meets ? nlohmann::ordered_json(*meets) : nullptr;
  out["goal_met"] = meets.has_value();
  return out;
}

nlohmann::ordered_json to_json(const Result& r) {
  return {{"samples", r.samples},
          {"samples_per_s", r.rate()},
          {"mb_per_s", r.mbps()},
          {"cpu_percent", r.cpu_percent},
          {"cpu_us_per_sample", r.cpu_us_per_sample()},
          {"lost", r.lost},
          {"seconds", r.seconds}};
}

}  // namespace

static int run(int argc, char** argv) {
  if (argc == 4 && std::strcmp(argv[1], "--publish-paced") == 0) {
    return publish_paced(static_cast<uint32_t>(std::stoul(argv[2])), std::stod(argv[3]));
  }
  if (argc == 6 && std::strcmp(argv[1], "--replay") == 0) {
    return replay(argv[2], static_cast<uint32_t>(std::stoul(argv[3])), std::stol(argv[4]), argv[5]);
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
  std::vector<long> replay_spins_us{0, 20, 50, 100};  // 0: sleeping only, the Replayer's default
  int replay_repeats = 3;
  std::vector<uint32_t> sizes_to_run{64u, 1024u, 16384u};
  std::vector<armstack::log::Compression> compressions{armstack::log::Compression::zstd,
                                                       armstack::log::Compression::lz4,
                                                       armstack::log::Compression::none};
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
    } else if (a == "--compressions" && i + 1 < argc) {
      compressions.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) {
        const auto c = armstack::log::compression_named(item);
        if (!c) {
          std::cerr << "bench_record: --compressions: '" << item
                    << "' is not one of zstd, lz4, none\n";
          return 2;
        }
        compressions.push_back(*c);
      }
    } else if (a == "--sizes" && i + 1 < argc) {
      sizes_to_run.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) {
        sizes_to_run.push_back(static_cast<uint32_t>(std::stoul(item)));
      }
    } else if (a == "--replay-spin-us" && i + 1 < argc) {
      replay_spins_us.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) {
        replay_spins_us.push_back(std::stol(item));
      }
    } else if (a == "--replay-repeats" && i + 1 < argc) {
      replay_repeats = std::max(1, std::stoi(argv[++i]));
    } else {
      std::cerr << "usage: bench_record [--json] [--seconds S] [--repeats N] [--domain D] "
                   "[--replay-seconds S] [--replay-spin-us N,N,...] [--replay-repeats N] "
                   "[--sizes 64,1024,16384]\n";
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
    // Per repeat: the raw peer, then the recorder with each compression.
    std::vector<Result> raws;
    std::vector<std::vector<Result>> recs(compressions.size());
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (int k = 0; k < repeats; ++k) {
      raws.push_back(run_raw(argv[0], domain, size, seconds));
      nlohmann::ordered_json run_json = {{"raw", to_json(raws.back())}};
      for (size_t c = 0; c < compressions.size(); ++c) {
        const std::string name(armstack::log::to_string(compressions[c]));
        recs[c].push_back(
            run_recorder(argv[0], domain, size, seconds,
                         (dir / ("record_" + std::to_string(size) + "_" + name + ".mcap")).string(),
                         compressions[c]));
        run_json["recorder_" + name] = to_json(recs[c].back());
      }
      runs.push_back(run_json);
    }
    // The run with the median rate of each; losses summed over all runs.
    const auto median = [](std::vector<Result> v) {
      std::sort(v.begin(), v.end(),
                [](const Result& a, const Result& b) { return a.rate() < b.rate(); });
      return v[v.size() / 2];
    };
    const Result raw = median(raws);
    nlohmann::ordered_json s;
    s["payload_bytes"] = size;
    s["raw"] = to_json(raw);
    nlohmann::ordered_json by_compression = nlohmann::ordered_json::object();
    for (size_t c = 0; c < compressions.size(); ++c) {
      Result rec = median(recs[c]);
      rec.lost = 0;
      for (const Result& r : recs[c]) rec.lost += r.lost;
      const double ratio = raw.rate() > 0 ? rec.rate() / raw.rate() : 0;
      const std::string name(armstack::log::to_string(compressions[c]));
      nlohmann::ordered_json r = to_json(rec);
      r["ratio_to_raw"] = ratio;
      r["goal_met"] = ratio >= 0.9 && rec.lost == 0;
      ok = ok && r["goal_met"].get<bool>();
      by_compression[name] = r;
      if (!json) {
        std::printf(
            "%6u B  raw %9.0f/s %8.1f MB/s cpu %5.1f%% %.2f us/sample lost %llu | %-4s recorder "
            "%9.0f/s %8.1f MB/s cpu %5.1f%% %.2f us/sample lost %llu | ratio %.3f\n",
            size, raw.rate(), raw.mbps(), raw.cpu_percent, raw.cpu_us_per_sample(),
            static_cast<unsigned long long>(raw.lost), name.c_str(), rec.rate(), rec.mbps(),
            rec.cpu_percent, rec.cpu_us_per_sample(), static_cast<unsigned long long>(rec.lost),
            ratio);
      }
    }
    s["recorder"] = by_compression;
    s["runs"] = runs;
    sizes.push_back(s);
  }
  out["sizes"] = sizes;
  out["replay_timing"] = run_replay_timing(argv[0], domain, replay_seconds, replay_spins_us,
                                           replay_repeats, (dir / "replay_timing.mcap").string());
  ok = ok && out["replay_timing"]["goal_met"].get<bool>();
  if (!json) {
    const auto& t = out["replay_timing"];
    std::printf(
        "replay timing, %s intervals: live delivery p99 %.1f us (DDS alone %.1f us, to the "
        "recorder %.1f us)\n",
        t["source_pacing_error"]["intervals"].dump().c_str(),
        t["live_delivery_error"]["p99_us"].get<double>(),
        t["live_delivery_error"]["delivery_only_p99_us"].get<double>(),
        t["source_pacing_error"]["p99_us"].get<double>());
    for (const auto& spin : t["by_spin"]) {
      std::printf(
          "  spin %5ld us: error p50 %.1f us p99 %.1f us (%.2f x live) max %.1f us; replayer sent "
          "late by p99 %.1f us, cpu %.0f%%%s\n",
          spin["spin_us"].get<long>(), spin["p50_us"].get<double>(), spin["p99_us"].get<double>(),
          spin["ratio_to_live_p99"].get<double>(), spin["max_us"].get<double>(),
          spin["replayer_late_p99_us"].get<double>(), spin["replayer_cpu_percent"].get<double>(),
          spin["all_received"].get<bool>() ? "" : " (samples missing)");
    }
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
