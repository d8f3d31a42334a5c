#pragma once
// Replayer: republishes an MCAP log (the armstack recording contract: "cdr"
// channels whose Schema is the IDL of the DDS type, QoS in the channel
// metadata) on DDS with the recorded timing.
//
// Messages go out in log_time order. Message i is published at
//   t0 + (log_time_i - log_time_first) / rate
// on the monotonic clock, t0 being when the first selected message goes out
// (absolute-time sleeping, so errors do not accumulate). Each sample keeps
// its recorded bytes and gets its publish_time as source timestamp.
//
// run() sets its thread's timer slack to 1 ns while it runs.
//
// Control: run() blocks; pause(), resume(), toggle_pause(), step() and
// stop() may be called from any other thread (a key handler, a signal
// watcher). While paused the clock is held: resuming continues with the
// recorded spacing from the current instant.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "armstack/security/keystore.hpp"

namespace armstack::replay {

struct Remap {
  std::string from;  // topic name prefix (an exact name is a prefix too)
  std::string to;
};
// "FROM:TO"; throws std::invalid_argument without ':' or with an empty FROM.
Remap parse_remap(const std::string& spec);
// The first remap whose FROM starts `topic` replaces that prefix.
std::string apply_remaps(const std::vector<Remap>& remaps, const std::string& topic);

struct ReplayOptions {
  std::string file;
  double rate = 1.0;  // 2.0 = twice as fast
  bool loop = false;
  std::string include;            // ECMAScript regex searched in the recorded topic name; "" = all
  std::string exclude;            // same; "" = none
  std::optional<double> start_s;  // seconds from the file's first message
  std::optional<double> end_s;
  std::vector<Remap> remaps;
  uint32_t domain = 0;
  std::string dds_config;  // "" = the built-in loopback config
  // DDS-Security identity to replay as (its grant must let it write what is
  // replayed: the keystore's "replayer"); nullopt = plain DDS.
  std::optional<security::IdentityFiles> security;
  // Before the first message, wait up to this long for every writer to
  // match a reader (discovery takes ~20 ms on loopback; a volatile sample
  // written before that is lost).
  std::chrono::nanoseconds wait_for_readers = std::chrono::seconds(1);
  // At the end, wait up to this long for reliable readers to acknowledge.
  std::chrono::nanoseconds drain = std::chrono::seconds(2);
  // Start paused (the CLI's step-through mode).
  bool start_paused = false;
  // Sleep until this long before a message is due, then busy-wait, for a
  // host whose wake-ups are late. Costs up to `spin` of CPU per message (a
  // 1 kHz topic with 300 us: 30 % of a core); see the README for what it
  // buys on the 2-core VM bench_record ran on.
  std::chrono::nanoseconds spin{0};
};

struct ReplayProgress {
  uint64_t published = 0;  // messages published so far (this pass)
  uint64_t total = 0;      // selected messages per pass
  double position_s = 0;   // recorded time of the last message, from the window start
  double duration_s = 0;   // recorded length of the window
  uint32_t pass = 1;       // 1, 2, ... with loop
  bool paused = false;
  bool finished = false;
};

// How late messages went out: the time from when each was due to just
// before its write. Not counted: the first message of each pass (it sets
// the clock), messages sent by step() and skipped ones.
struct ReplayTiming {
  uint64_t messages = 0;
  double late_p50_us = 0;
  double late_p99_us = 0;
  double late_max_us = 0;
};

// Messages of one topic that could not be published (a keyed sample whose
// key does not decode): skipped, the rest of the log still goes out. Counted
// over all passes of a --loop.
struct SkippedMessages {
  std::string topic;  // as recorded
  uint64_t count = 0;
  double first_at_s = 0;    // the first one skipped, in seconds from the log's first message
  std::string first_error;  // why, with the byte offset and field
};

struct ChannelSummary {
  std::string recorded_topic;
  std::string topic;  // after remapping
  std::string type_name;
  uint64_t messages = 0;
};

class Replayer {
 public:
  // Opens the file, selects channels and creates one writer each. Throws
  // log::LogError for a bad file, std::invalid_argument for bad options,
  // dds::Error when a writer cannot be created.
  explicit Replayer(ReplayOptions options);
  ~Replayer();
  Replayer(const Replayer&) = delete;
  Replayer& operator=(const Replayer&) = delete;

  // Publishes until the end (every pass with loop) or stop(). Returns the
  // number of messages published. A message whose key cannot be read is
  // skipped and counted (undecodable()); DDS errors throw.
  uint64_t run();

  void pause();
  void resume();
  void toggle_pause();
  // While paused: publish the next message now and stay paused.
  void step();
  void stop();

  [[nodiscard]] ReplayProgress progress() const;
  [[nodiscard]] ReplayTiming timing() const;  // over all passes so far
  // Per topic, messages skipped because their key could not be read.
  [[nodiscard]] std::vector<SkippedMessages> undecodable() const;
  [[nodiscard]] const std::vector<ChannelSummary>& channels() const;
  // Channels of the file that were not replayed and why (filtered, no schema, ...).
  [[nodiscard]] const std::vector<std::string>& skipped() const;
  // Topics (as published) that still had no reader when the wait for
  // readers ended and the replay began: their first messages, at least,
  // reached nobody. Set once run() has started publishing.
  [[nodiscard]] const std::vector<std::string>& unmatched_at_start() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace armstack::replay
