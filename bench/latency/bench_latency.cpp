// bench_latency: how long a goal takes to become a motor command, hop by hop, against
// the raw Cyclone DDS round trip between two processes measured in the same run.
//
// Floor: this executable forks itself as an echo (`--echo DOMAIN`, hidden) that answers
// armstack_CancelRequest samples on bench/ping with the same sample on bench/pong from a
// Cyclone listener; this side sends the next ping from its own pong listener. Both use the
// stack's default loopback configuration (dds::Participant default) and the "request" QoS
// profile. After a warm-up, >= 10,000 round trips; floor one-way = RTT p50 / 2.
//
// Stack: for each deployment, <source>/deploy/<name>.pbtxt on domain D under the supervisor
// (libs/launch; output in build/bench-logs/latency-<name>.log); launch-to-ready is the time
// until the supervisor sees every process ready, confirmed by a ready planner on the health
// topic. This process is then the client: it writes GoalPose on arm3r/goal ("command")
// and observes arm3r/cartesian_trajectory, arm3r/joint_trajectory ("trajectory") and
// arm3r/motor_command ("control", keep-last 64) from listeners, arm3r/goal_status
// ("status") from a waitset. Per goal (a 1 cm LIN move of 0.05 s, alternating between two
// targets), after the previous one has ended (a goal sent while one is active would be
// planned 50 ms ahead as a preemption) and a random [0, 1) ms more (see below):
//   goal_to_planner   cartesian trajectory stamp - goal stamp
//   planner_to_ik     joint trajectory stamp     - cartesian trajectory stamp
//   ik_to_controller  first motor command with this goal_id (its stamp is the controller
//                     tick that used the trajectory) - joint trajectory stamp
//   e2e               first motor command stamp  - goal stamp   (3 hops)
//   transport         reception here - source stamp, per observed topic
// All stamps are dds_time() (wall clock) on one host. A goal without a final status
// within 5 s is lost. ratio_to_floor = per_service e2e p50 / (3 x floor one-way).
// Interleaved spaced floor: after each goal, one ping through the echo, idle as long as
// the goal took; ratio_to_interleaved_spaced_floor = per_service e2e p50 / (3 x its
// one-way p50), the transport goal (<= 1.3).
//
// Usage: bench_latency [--json] [--goals N] [--deployments per_service,all_in_one]
//                      [--domain D] [--round-trips N] [--time-limit S]

#include <dds/dds.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "armstack/bench/support.hpp"
#include "armstack/config/deployment.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/launch/security.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/planning/motion_planner.hpp"
#include "armstack/runtime/child_process.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/stop.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::bench {
namespace {

namespace topics = runtime::topics;

constexpr const char* kRobot = "arm3r";
constexpr const char* kPingTopic = "bench/ping";
constexpr const char* kPongTopic = "bench/pong";
constexpr int kStackHops = 3;  // planner, ik, controller
constexpr int kFloorWarmup = 1000;
constexpr int kSpacedRoundTrips = 200;
constexpr std::chrono::milliseconds kSpacedFloorPause{50};
constexpr int kWarmupGoals = 3;  // the first one moves from the start pose: not a small move
constexpr auto kGoalTimeout = 5s;
constexpr auto kWarmupGoalTimeout = 15s;
constexpr double kMoveDuration = 0.05;
// The bench's goals alternate between these two targets (1 cm apart).
constexpr double kTargets[2][3] = {{0.35, 0.25, 0.55}, {0.34, 0.25, 0.55}};
// Issue 18's compute goal: a 2 s LIN goal (201 points) in <= 100 us of planner + ik.
constexpr double kComputeGoalDuration = 2.0;
constexpr double kComputeGoalUs = 100.0;
constexpr int kComputeRepeats = 300;
constexpr const char* kHopNames[kStackHops] = {"goal_to_planner", "planner_to_ik",
                                               "ik_to_controller"};

// ---------------------------------------------------------------- options, paths

struct Options {
  bool json = false;
  int goals = 100;  // the default run stays within two minutes; --goals for more
  std::vector<std::string> deployments{"per_service", "all_in_one"};
  std::optional<uint32_t> domain;
  int round_trips = 10000;
  double time_limit_s = 0;  // 0: derived from the work
  std::optional<uint32_t> echo_domain;
  // Also per_service_secure (DDS-Security), on a domain of its own beside
  // the plain per_service, with this process as its operator.
  bool secure = false;
  bool compute_only = false;  // the stages' compute, no deployment
};

void usage(std::ostream& out) {
  out << "usage: bench_latency [--json] [--goals N] [--deployments per_service,all_in_one]\n"
         "                     [--domain D] [--round-trips N] [--time-limit S]\n"
         "  --goals N         measured goals per deployment (default 100), after "
      << kWarmupGoals
      << " warm-up goals\n"
         "  --deployments L   comma-separated deploy/<name>.pbtxt (default "
         "per_service,all_in_one)\n"
         "  --domain D        DDS domain (default: a free one from 200 + pid % 30)\n"
         "  --round-trips N   floor ping-pong round trips after warm-up (default 10000)\n"
         "  --time-limit S    hard limit for the whole run (default 300 + 2 s x goals x "
         "deployments)\n"
         "  --secure          also per_service_secure (DDS-Security) beside per_service; "
         "reports secure_ratio = secure e2e p50 / plain e2e p50\n"
         "  --compute-only    only the planner's and the ik service's compute per goal (no "
         "deployment)\n"
         "  --json            print one JSON object instead of a table\n";
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, sep);) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Returns nullopt after printing usage (exit code in `code`).
std::optional<Options> parse(int argc, char** argv, int& code) {
  Options o;
  auto value = [&](int& i) -> std::string {
    if (i + 1 >= argc) throw std::invalid_argument(std::string(argv[i]) + " needs a value");
    return argv[++i];
  };
  auto integer = [](const std::string& flag, const std::string& text, long min, long max) {
    size_t used = 0;
    long v = 0;
    try {
      v = std::stol(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || v < min || v > max) {
      throw std::invalid_argument(flag + " wants an integer in [" + std::to_string(min) + ", " +
                                  std::to_string(max) + "], not '" + text + "'");
    }
    return v;
  };
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--json") {
        o.json = true;
      } else if (a == "--goals") {
        o.goals = static_cast<int>(integer(a, value(i), 1, 1000000));
      } else if (a == "--deployments") {
        o.deployments = split(value(i), ',');
        if (o.deployments.empty()) throw std::invalid_argument("--deployments is empty");
      } else if (a == "--domain") {
        o.domain = static_cast<uint32_t>(integer(a, value(i), 0, 230));
      } else if (a == "--round-trips") {
        o.round_trips = static_cast<int>(integer(a, value(i), 100, 10000000));
      } else if (a == "--time-limit") {
        o.time_limit_s = static_cast<double>(integer(a, value(i), 10, 86400));
      } else if (a == "--secure") {
        o.secure = true;
      } else if (a == "--compute-only") {
        o.compute_only = true;
      } else if (a == "--echo") {
        o.echo_domain = static_cast<uint32_t>(integer(a, value(i), 0, 230));
      } else if (a == "--help" || a == "-h") {
        usage(std::cout);
        code = 0;
        return std::nullopt;
      } else {
        throw std::invalid_argument("unknown option '" + a + "'");
      }
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "bench_latency: " << e.what() << "\n";
    usage(std::cerr);
    code = 1;
    return std::nullopt;
  }
  return o;
}

// ---------------------------------------------------------------- statistics

// The hard time limit: `expired()` turns true at the limit (the loops then end cleanly);
// if cleanup has not finished 30 s later, every child still registered gets SIGTERM, then
// SIGKILL, and the process exits with 3.
class Watchdog {
 public:
  explicit Watchdog(std::chrono::seconds limit)
      : thread_([this, limit] {
          std::unique_lock lock(mutex_);
          if (cv_.wait_for(lock, limit, [this] { return done_; })) return;
          expired_.store(true);
          std::cerr << "bench_latency: time limit of " << limit.count() << " s reached, stopping\n";
          if (cv_.wait_for(lock, 30s, [this] { return done_; })) return;
          std::vector<pid_t> pids;
          {
            std::lock_guard children(g_children_mutex);
            pids = g_children;
          }
          for (pid_t pid : pids) ::kill(pid, SIGTERM);
          std::this_thread::sleep_for(10s);
          for (pid_t pid : pids) ::kill(pid, SIGKILL);
          std::cerr << "bench_latency: cleanup did not finish; exiting\n";
          std::_Exit(3);
        }) {}
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;
  ~Watchdog() {
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  [[nodiscard]] bool expired() const { return expired_.load(); }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::atomic<bool> expired_{false};
  std::thread thread_;  // last: starts after the members it uses
};

struct Abort {
  const runtime::StopSource& stop;
  const Watchdog& watchdog;
  [[nodiscard]] bool requested() const { return stop.stop_requested() || watchdog.expired(); }
};

// ---------------------------------------------------------------- listeners

// Sets a data-available listener on `reader`; removed (waiting for a running callback)
// when this goes out of scope, so declare it after what the callback uses.
class DataListener {
 public:
  DataListener(dds_entity_t reader, void* arg, void (*callback)(dds_entity_t, void*))
      : reader_(reader) {
    dds_listener_t* listener = dds_create_listener(arg);
    dds_lset_data_available(listener, callback);
    const dds_return_t rc = dds_set_listener(reader, listener);
    dds_delete_listener(listener);  // the reader keeps a copy
    dds::check(rc, "set data-available listener");
  }
  DataListener(const DataListener&) = delete;
  DataListener& operator=(const DataListener&) = delete;
  ~DataListener() { (void)dds_set_listener(reader_, nullptr); }

 private:
  dds_entity_t reader_;
};

// Listener callbacks run on Cyclone's threads: nothing may escape them.
template <class Fn>
void guarded_callback(Fn&& fn) noexcept {
  try {
    fn();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_latency: listener: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "bench_latency: listener: unknown exception\n");
  }
}

// ---------------------------------------------------------------- floor: ping-pong

struct Echo {
  dds::Reader<armstack_CancelRequest>* ping = nullptr;
  dds_entity_t pong = 0;
};

void on_ping(dds_entity_t, void* arg) {
  auto* echo = static_cast<Echo*>(arg);
  guarded_callback([&] {
    echo->ping->take_each([&](const armstack_CancelRequest& s, const dds_sample_info_t&) {
      (void)dds_write(echo->pong, &s);  // unchanged: the stamp is the ping's
    });
  });
}

// The echo side (`--echo DOMAIN`): answers until SIGTERM or until its parent goes.
int run_echo(uint32_t domain) {
  runtime::StopSource stop;
  runtime::SignalStopper signals(stop);
  const pid_t parent = ::getppid();
  dds::Participant participant{dds::DomainOptions(domain)};
  dds::Reader<armstack_CancelRequest> ping(participant, kPingTopic, dds::profile("request"));
  dds::Writer<armstack_CancelRequest> pong(participant, kPongTopic, dds::profile("request"));
  Echo echo{&ping, pong.handle()};
  DataListener listener(ping.handle(), &echo, on_ping);
  while (!stop.wait_for(500ms)) {
    if (::getppid() != parent) break;
  }
  return 0;
}

struct PingPong {
  dds::Reader<armstack_CancelRequest>* pong = nullptr;
  dds_entity_t ping = 0;
  int warmup = 0;
  int total = 0;
  std::mutex mutex;
  std::condition_variable cv;
  uint64_t expected = 0;  // id of the ping in flight
  int received = 0;
  int kicks = 0;
  bool spaced = false;  // the main thread sends each ping after a pause, not the pong listener
  Clock::time_point last_progress;
  std::vector<double> rtt_us;

  [[nodiscard]] bool done() const { return received >= warmup + total; }
  void send_locked() {
    armstack_CancelRequest s{};
    s.goal_id = ++expected;
    s.stamp.seq = expected;
    s.stamp.source_time_ns = dds_time();
    (void)dds_write(ping, &s);
  }
};

void on_pong(dds_entity_t, void* arg) {
  auto* pp = static_cast<PingPong*>(arg);
  guarded_callback([&] {
    pp->pong->take_each([&](const armstack_CancelRequest& s, const dds_sample_info_t&) {
      const int64_t now = dds_time();
      std::lock_guard lock(pp->mutex);
      if (s.goal_id != pp->expected || pp->done()) return;  // a late answer to a re-sent ping
      if (++pp->received > pp->warmup) pp->rtt_us.push_back(us(now - s.stamp.source_time_ns));
      pp->last_progress = Clock::now();
      if (pp->done() || pp->spaced) {
        pp->cv.notify_all();
      } else {
        pp->send_locked();
      }
    });
  });
}

struct Floor {
  double rtt_p50_us = 0;
  double rtt_p99_us = 0;
  double one_way_us = 0;
  int round_trips = 0;
  int resent = 0;
};

// Back to back (spacing 0) the receiving threads and CPUs stay hot; with a
// pause between pings, as between goals, each ping wakes an idle receiver.
Floor measure_floor(const dds::Participant& participant, const Paths& paths, int round_trips,
                    const Abort& abort, std::chrono::milliseconds spacing = 0ms) {
  const uint32_t domain = participant.domain_id();
  dds::Writer<armstack_CancelRequest> ping(participant, kPingTopic, dds::profile("request"));
  dds::Reader<armstack_CancelRequest> pong(participant, kPongTopic, dds::profile("request"));
  PingPong pp;
  pp.pong = &pong;
  pp.ping = ping.handle();
  pp.spaced = spacing > 0ms;
  pp.warmup = pp.spaced ? 10 : kFloorWarmup;
  pp.total = round_trips;
  pp.rtt_us.reserve(static_cast<size_t>(round_trips));
  DataListener listener(pong.handle(), &pp, on_pong);
  // The echo writes nothing on stdout; send whatever it says to stderr.
  Child echo(runtime::spawn({{paths.self.string(), "--echo", std::to_string(domain)},
                             {},
                             STDERR_FILENO,
                             STDERR_FILENO}),
             "echo");
  if (!ping.wait_for_readers(1, 20s) || !pong.wait_for_writers(1, 20s)) {
    throw std::runtime_error("the echo process did not match bench/ping and bench/pong in 20 s");
  }
  {
    std::unique_lock lock(pp.mutex);
    pp.last_progress = Clock::now();
    pp.send_locked();
    const auto deadline = Clock::now() + 120s;
    int answered = 0;
    while (!pp.done()) {
      pp.cv.wait_for(lock, 100ms);
      if (pp.done()) break;
      if (pp.spaced && pp.received > answered) {
        answered = pp.received;
        lock.unlock();
        std::this_thread::sleep_for(spacing);
        lock.lock();
        pp.last_progress = Clock::now();
        pp.send_locked();
        continue;
      }
      if (abort.requested() || Clock::now() > deadline) {
        throw std::runtime_error("floor ping-pong did not finish (" + std::to_string(pp.received) +
                                 " round trips)");
      }
      if (echo.poll()) throw std::runtime_error("the echo process exited");
      // A ping or pong lost before both sides matched each other: send a new one.
      if (Clock::now() - pp.last_progress > 200ms) {
        ++pp.kicks;
        pp.last_progress = Clock::now();
        pp.send_locked();
      }
    }
  }
  const int code = echo.stop(5s);
  if (code != 0) std::cerr << "bench_latency: echo exited with " << code << "\n";
  std::lock_guard lock(pp.mutex);
  Floor f;
  f.rtt_p50_us = percentile(pp.rtt_us, 0.50);
  f.rtt_p99_us = percentile(pp.rtt_us, 0.99);
  f.one_way_us = f.rtt_p50_us / 2;
  f.round_trips = static_cast<int>(pp.rtt_us.size());
  f.resent = pp.kicks;
  return f;
}

// ---------------------------------------------------------------- stack: observer

// What the observer saw of the goal in flight (times in ns, dds_time()).
struct GoalTrace {
  int64_t goal = 0;
  int64_t cartesian = 0, cartesian_rx = 0;
  int64_t joint = 0, joint_rx = 0;
  int64_t command = 0, command_rx = 0;
  bool has_cartesian = false, has_joint = false, has_command = false;
  bool goal_stamp_matches = true;  // trajectories carry the goal's stamp back
};

struct Observer {
  dds::Reader<armstack_CartesianTrajectory>* cartesian = nullptr;
  dds::Reader<armstack_JointTrajectory>* joint = nullptr;
  dds::Reader<armstack_MotorCommand>* commands = nullptr;
  std::mutex mutex;
  uint64_t goal_id = 0;
  GoalTrace trace;
  uint64_t commands_seen = 0;

  void start(uint64_t id) {
    std::lock_guard lock(mutex);
    goal_id = id;
    trace = {};
  }
};

void on_cartesian(dds_entity_t, void* arg) {
  auto* o = static_cast<Observer*>(arg);
  guarded_callback([&] {
    o->cartesian->take_each([&](const armstack_CartesianTrajectory& t, const dds_sample_info_t&) {
      const int64_t now = dds_time();
      std::lock_guard lock(o->mutex);
      if (t.goal_id != o->goal_id || o->trace.has_cartesian) return;
      o->trace.has_cartesian = true;
      o->trace.cartesian = t.stamp.source_time_ns;
      o->trace.cartesian_rx = now;
      if (o->trace.goal != 0 && t.goal_stamp.source_time_ns != o->trace.goal) {
        o->trace.goal_stamp_matches = false;
      }
    });
  });
}

void on_joint(dds_entity_t, void* arg) {
  auto* o = static_cast<Observer*>(arg);
  guarded_callback([&] {
    o->joint->take_each([&](const armstack_JointTrajectory& t, const dds_sample_info_t&) {
      const int64_t now = dds_time();
      std::lock_guard lock(o->mutex);
      if (t.goal_id != o->goal_id || o->trace.has_joint) return;
      o->trace.has_joint = true;
      o->trace.joint = t.stamp.source_time_ns;
      o->trace.joint_rx = now;
    });
  });
}

void on_command(dds_entity_t, void* arg) {
  auto* o = static_cast<Observer*>(arg);
  guarded_callback([&] {
    o->commands->take_each([&](const armstack_MotorCommand& c, const dds_sample_info_t&) {
      const int64_t now = dds_time();
      std::lock_guard lock(o->mutex);
      ++o->commands_seen;
      if (c.goal_id != o->goal_id || o->trace.has_command) return;
      o->trace.has_command = true;
      o->trace.command = c.stamp.source_time_ns;
      o->trace.command_rx = now;
    });
  });
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The last `lines` lines of `text`.
std::string tail(const std::string& text, size_t lines) {
  size_t at = text.size();
  for (size_t n = 0; n <= lines; ++n) {
    if (at == 0) return text;
    at = text.rfind('\n', at - 1);
    if (at == std::string::npos) return text;
  }
  return text.substr(at + 1);
}

std::vector<pid_t> started_pids(const std::string& output) {
  std::vector<pid_t> pids;
  const std::regex started(R"(started \S+ \(pid (\d+)\))");
  for (std::sregex_iterator it(output.begin(), output.end(), started), end; it != end; ++it) {
    pids.push_back(static_cast<pid_t>(std::stoi((*it)[1])));
  }
  return pids;
}

uint64_t random_base() {
  std::random_device entropy;
  std::mt19937_64 rng((static_cast<uint64_t>(entropy()) << 32) ^ entropy() ^
                      static_cast<uint64_t>(::getpid()));
  return (rng() >> 12) | 1;  // < 2^52: goal ids stay exact as JSON numbers
}

struct Samples {
  std::vector<double> e2e, goal_to_joint;
  std::vector<double> hop[kStackHops];
  std::vector<double> transport_cartesian, transport_joint, transport_command;
};

Json summary(const std::vector<double>& v) {
  return Json{{"p50", number(percentile(v, 0.5))}, {"p99", number(percentile(v, 0.99))}};
}

Json run_deployment(const dds::Participant& participant, const Paths& paths,
                    const std::string& name, int goal_count, uint64_t& next_id, const Floor& floor,
                    const Abort& abort, bool quiet, const fs::path& security_dir = {}) {
  const fs::path deployment = paths.source / "deploy" / (name + ".pbtxt");
  if (!fs::exists(deployment)) throw std::runtime_error("no deployment " + deployment.string());
  const fs::path cli = paths.bin / "armstack";
  if (::access(cli.c_str(), X_OK) != 0) {
    throw std::runtime_error(cli.string() + " is missing: build the armstack targets first");
  }
  auto say = [&](const std::string& line) {
    if (!quiet) std::cerr << "[" << name << "] " << line << std::endl;
  };

  // The client's endpoints exist before the launch, so discovery overlaps the start-up.
  const std::string robot = kRobot;
  dds::Writer<armstack_GoalPose> goals(participant, topics::name(robot, topics::kGoal),
                                       dds::profile("command"));
  dds::Reader<armstack_GoalStatus> statuses(participant, topics::name(robot, topics::kGoalStatus),
                                            dds::profile("status"));
  dds::Reader<armstack_CartesianTrajectory> cartesian(
      participant, topics::name(robot, topics::kCartesianTrajectory), dds::profile("trajectory"));
  dds::Reader<armstack_JointTrajectory> joint(
      participant, topics::name(robot, topics::kJointTrajectory), dds::profile("trajectory"));
  dds::QosProfile control = dds::profile("control");
  control.name = "control_observer";
  control.history_depth = 64;  // keep every joint's first command of a goal
  control.partitions = dds::every_partition();
  dds::Reader<armstack_MotorCommand> commands(participant,
                                              topics::name(robot, topics::kMotorCommand), control);
  runtime::HealthMonitor health(participant, robot);
  Observer observer;
  observer.cartesian = &cartesian;
  observer.joint = &joint;
  observer.commands = &commands;
  DataListener cartesian_listener(cartesian.handle(), &observer, on_cartesian);
  DataListener joint_listener(joint.handle(), &observer, on_joint);
  DataListener command_listener(commands.handle(), &observer, on_command);
  dds::WaitSet waitset(participant);
  waitset.attach(statuses.condition(), 1);

  std::error_code ec;
  fs::create_directories(paths.logs, ec);
  const fs::path log = paths.logs / ("latency-" + name + ".log");
  std::ofstream log_out(log);
  if (!log_out) throw std::runtime_error("cannot write " + log.string());
  std::mutex log_mutex;
  const config::LoadedDeployment loaded = config::load_deployment(deployment);
  launch::SupervisorOptions supervised;
  supervised.domain = participant.domain_id();
  supervised.bin_dir = paths.bin;
  supervised.security_dir = security_dir;
  supervised.security_identity = participant.identity();  // one identity per process and domain
  supervised.on_line = [&](const std::string& who, const std::string& line) {
    const std::lock_guard lock(log_mutex);
    log_out << "[" << who << "] " << line << std::endl;
  };
  const auto launched = Clock::now();
  launch::BackgroundSupervisor launcher(loaded, supervised);
  say("supervising " + deployment.string() + " on domain " +
      std::to_string(participant.domain_id()) + ", log " + log.string());

  Json result;
  result["hops"] = kStackHops;
  result["goals"] = goal_count;

  // Launch to ready: the launcher's own announcement, then our own view of the planner.
  std::optional<double> ready_s, planner_ready_s;
  const auto ready_deadline = launched + 60s;
  while (!ready_s || !planner_ready_s) {
    health.update();
    const double elapsed = std::chrono::duration<double>(Clock::now() - launched).count();
    if (!planner_ready_s && health.ready("planner")) planner_ready_s = elapsed;
    if (!ready_s && launcher.wait_ready(std::chrono::duration<double>(0))) ready_s = elapsed;
    if (abort.requested() || Clock::now() > ready_deadline) {
      throw std::runtime_error("the stack was not ready within 60 s:\n" + tail(read_text(log), 20));
    }
    std::this_thread::sleep_for(2ms);
  }
  result["launch_to_ready_s"] = number(*ready_s, 1000);
  result["launch_to_planner_ready_s"] = number(*planner_ready_s, 1000);
  say("all services ready " + std::to_string(*ready_s) + " s after launch");

  // Every observed stream connected and the controller commanding (holding) already.
  const auto connect_deadline = Clock::now() + 10s;
  for (;;) {
    uint64_t seen = 0;
    {
      std::lock_guard lock(observer.mutex);
      seen = observer.commands_seen;
    }
    if (goals.matched() > 0 && cartesian.matched() > 0 && joint.matched() > 0 &&
        commands.matched() > 0 && statuses.matched() > 0 && seen > 0) {
      break;
    }
    if (Clock::now() > connect_deadline || abort.requested()) {
      throw std::runtime_error("stack ready but the benchmark's endpoints did not all match");
    }
    std::this_thread::sleep_for(5ms);
  }

  // The spaced floor, interleaved with the goals: after each goal, one ping
  // through an echo process that has been idle as long as the goal took, as
  // the stack's receivers were. Drift in the host then hits both alike.
  dds::Writer<armstack_CancelRequest> ping(participant, kPingTopic, dds::profile("request"));
  dds::Reader<armstack_CancelRequest> pong(participant, kPongTopic, dds::profile("request"));
  PingPong pp;
  pp.pong = &pong;
  pp.ping = ping.handle();
  pp.spaced = true;
  pp.total = std::numeric_limits<int>::max();
  DataListener pong_listener(pong.handle(), &pp, on_pong);
  Child echo(
      runtime::spawn({{paths.self.string(), "--echo", std::to_string(participant.domain_id())},
                      {},
                      STDERR_FILENO,
                      STDERR_FILENO}),
      "echo");
  if (!ping.wait_for_readers(1, 20s) || !pong.wait_for_writers(1, 20s)) {
    throw std::runtime_error("the echo process did not match bench/ping and bench/pong in 20 s");
  }
  std::vector<double> interleaved_one_way;
  int interleaved_lost = 0;
  const auto interleaved_ping = [&]() -> std::optional<double> {
    std::unique_lock lock(pp.mutex);
    const int before = pp.received;
    pp.send_locked();
    if (!pp.cv.wait_for(lock, 1s, [&] { return pp.received > before; })) return std::nullopt;
    return pp.rtt_us.back() / 2;
  };

  const armstack_Vec3 targets[2] = {{kTargets[0][0], kTargets[0][1], kTargets[0][2]},
                                    {kTargets[1][0], kTargets[1][1], kTargets[1][2]}};
  Samples samples;
  int lost = 0, failed = 0, incomplete = 0, stamp_mismatch = 0;
  std::map<std::string, int> outcomes;
  // The final status comes from the controller's 1 kHz tick: a goal sent right after it
  // would always reach the controller at the same phase of its loop. A random delay of
  // [0, 1) ms before each goal samples that phase uniformly.
  std::mt19937 phase_rng(20261214);
  std::uniform_int_distribution<int> phase_us(0, 999);
  const auto goals_started = Clock::now();
  for (int i = 0; i < kWarmupGoals + goal_count && !abort.requested(); ++i) {
    const bool warmup = i < kWarmupGoals;
    const uint64_t id = next_id++;
    std::this_thread::sleep_for(std::chrono::microseconds(phase_us(phase_rng)));
    observer.start(id);
    armstack_GoalPose goal{};
    goal.goal_id = id;
    goal.position = targets[i % 2];
    goal.duration_s = kMoveDuration;
    goal.mode = armstack_TRAJ_STRETCH;
    goal.motion = armstack_MOTION_LIN;
    goal.time_law = armstack_LAW_QUINTIC;
    goals.write(goal);
    {
      std::lock_guard lock(observer.mutex);
      observer.trace.goal = goal.stamp.source_time_ns;
    }
    // Wait for the end: the planner's "succeeded" (after every controller's), or any
    // stage's rejected/aborted/preempted.
    std::optional<std::string> outcome;
    const auto deadline = Clock::now() + (warmup ? kWarmupGoalTimeout : kGoalTimeout);
    while (!outcome && Clock::now() < deadline && !abort.requested()) {
      waitset.wait(50ms);
      statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
        if (s.goal_id != id || outcome) return;
        const std::string_view stage(s.stage);
        if (s.state == armstack_GOAL_SUCCEEDED && stage == "planner") {
          outcome = "succeeded";
        } else if (s.state == armstack_GOAL_REJECTED) {
          outcome = "rejected by " + std::string(stage) + ": " + s.text;
        } else if (s.state == armstack_GOAL_ABORTED) {
          outcome = "aborted by " + std::string(stage) + ": " + s.text;
        } else if (s.state == armstack_GOAL_PREEMPTED) {
          outcome = "preempted (" + std::string(stage) + ")";
        }
      });
    }
    if (abort.requested()) break;  // not lost: we stopped waiting
    GoalTrace t;
    {
      std::lock_guard lock(observer.mutex);
      t = observer.trace;
    }
    const auto one_way = interleaved_ping();
    if (!warmup && one_way) interleaved_one_way.push_back(*one_way);
    if (!warmup && !one_way) ++interleaved_lost;
    if (warmup) {
      if (!outcome || *outcome != "succeeded") {
        say("warm-up goal " + std::to_string(i + 1) + ": " + outcome.value_or("no final status"));
      }
      continue;
    }
    if (!outcome) {
      ++lost;
      say("goal " + std::to_string(id) + ": no final status within 5 s (lost)");
      continue;
    }
    if (*outcome != "succeeded") {
      ++failed;
      ++outcomes[outcome->substr(0, outcome->find(':'))];
      if (failed <= 5) say("goal " + std::to_string(id) + ": " + *outcome);
    }
    if (!t.has_cartesian || !t.has_joint || !t.has_command) {
      ++incomplete;
      continue;
    }
    if (!t.goal_stamp_matches) ++stamp_mismatch;
    samples.e2e.push_back(us(t.command - t.goal));
    samples.goal_to_joint.push_back(us(t.joint - t.goal));
    samples.hop[0].push_back(us(t.cartesian - t.goal));
    samples.hop[1].push_back(us(t.joint - t.cartesian));
    samples.hop[2].push_back(us(t.command - t.joint));
    samples.transport_cartesian.push_back(us(t.cartesian_rx - t.cartesian));
    samples.transport_joint.push_back(us(t.joint_rx - t.joint));
    samples.transport_command.push_back(us(t.command_rx - t.command));
    const int done = i + 1 - kWarmupGoals;
    if (done % 100 == 0) say(std::to_string(done) + "/" + std::to_string(goal_count) + " goals");
  }
  const double goals_s = std::chrono::duration<double>(Clock::now() - goals_started).count();
  if (const int code = echo.stop(5s); code != 0) {
    std::cerr << "bench_latency: echo exited with " << code << "\n";
  }

  // Shut down: the supervisor stops the processes in reverse order.
  const int launcher_code = launcher.stop();
  std::vector<pid_t> left;
  {
    const std::lock_guard lock(log_mutex);
    log_out.flush();
  }
  for (pid_t pid : started_pids(read_text(log))) {
    if (alive(pid)) left.push_back(pid);
  }
  for (pid_t pid : left) {  // started by our supervisor: stop them by PID, report them
    std::cerr << "bench_latency: pid " << pid << " started by the supervisor is still running\n";
    ::kill(pid, SIGTERM);
  }
  if (abort.requested()) throw std::runtime_error("stopped before the end of " + name);

  const double e2e_p50 = percentile(samples.e2e, 0.5);
  result["measured"] = samples.e2e.size();
  result["lost"] = lost;
  result["failed"] = failed;
  if (!outcomes.empty()) result["failed_by"] = outcomes;
  result["incomplete"] = incomplete;
  result["e2e_p50_us"] = number(e2e_p50);
  result["e2e_p99_us"] = number(percentile(samples.e2e, 0.99));
  Json hop_p50, hop_p99, hop_ratio;
  for (int h = 0; h < kStackHops; ++h) {
    const double p50 = percentile(samples.hop[h], 0.5);
    hop_p50[kHopNames[h]] = number(p50);
    hop_p99[kHopNames[h]] = number(percentile(samples.hop[h], 0.99));
    hop_ratio[kHopNames[h]] = number(p50 / floor.one_way_us);
  }
  result["hop_p50_us"] = hop_p50;
  result["hop_p99_us"] = hop_p99;
  result["hop_ratio_to_floor"] = hop_ratio;
  result["e2e_ratio_to_floor"] = number(e2e_p50 / (kStackHops * floor.one_way_us));
  const double spaced_one_way = percentile(interleaved_one_way, 0.5);
  result["interleaved_spaced_floor"] =
      Json{{"one_way_p50_us", number(spaced_one_way)},
           {"one_way_p99_us", number(percentile(interleaved_one_way, 0.99))},
           {"pings", interleaved_one_way.size()},
           {"lost", interleaved_lost}};
  result["e2e_ratio_to_interleaved_spaced_floor"] =
      number(e2e_p50 / (kStackHops * spaced_one_way), 1000);
  result["goal_to_joint_trajectory_p50_us"] = number(percentile(samples.goal_to_joint, 0.5));
  result["transport_us"] = Json{{"cartesian_trajectory", summary(samples.transport_cartesian)},
                                {"joint_trajectory", summary(samples.transport_joint)},
                                {"motor_command", summary(samples.transport_command)}};
  if (stamp_mismatch > 0) result["goal_stamp_mismatches"] = stamp_mismatch;
  result["goals_wall_s"] = number(goals_s, 1000);
  result["launcher_exit_code"] = launcher_code;
  result["left_running"] = left;
  result["log"] = log.string();
  say("done: " + std::to_string(samples.e2e.size()) + " measured, " + std::to_string(lost) +
      " lost, launcher exit " + std::to_string(launcher_code));
  return result;
}

// ---------------------------------------------------------------- compute

// CPU time of the stages' own work on one goal, apart from transport: the planner's
// MotionPlanner::plan (path, IK of every point, limit checks) and the ik service's
// model::solve_path (the joint trajectory, from the Cartesian points as the message
// carries them), the very calls the services make per goal. Thread CPU time
// (CLOCK_THREAD_CPUTIME_ID), so a preempted run costs nothing extra; the two stages run
// alternately, kComputeRepeats times each, and the medians are reported.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

Json measure_compute(const config::RobotConfig& robot, double duration_s) {
  const planning::MotionPlanner planner(robot);
  const model::RobotKinematics& kinematics = planner.kinematics();
  // From rest at the first target to the second, as the bench's goals go.
  model::CartesianState at_start;
  at_start.position = {kTargets[0][0], kTargets[0][1], kTargets[0][2]};
  const auto start = kinematics.inverse(at_start, config::initial_positions(robot));
  if (!start) throw std::runtime_error("compute: first target: " + start.error().message);
  planning::MotionRequest request;
  request.start = planning::StartState::at_rest(start->position);
  request.target = {kTargets[1][0], kTargets[1][1], kTargets[1][2]};
  request.motion = planning::Motion::lin;
  request.law = planning::Law::quintic;
  request.duration = duration_s;
  std::vector<double> planner_us, ik_us;
  size_t points = 0;
  for (int r = 0; r < kComputeRepeats; ++r) {
    const double t0 = thread_cpu_us();
    const auto plan = planner.plan(request);
    const double t1 = thread_cpu_us();
    if (!plan) throw std::runtime_error("compute: plan: " + plan.error().message);
    points = plan->times.size();
    std::vector<model::CartesianState> path(points);
    const double t2 = thread_cpu_us();
    for (size_t i = 0; i < points; ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      path[i].position = plan->p.row(row).transpose();
      path[i].velocity = plan->v.row(row).transpose();
      path[i].acceleration = plan->a.row(row).transpose();
    }
    model::JointPath joints;
    const auto failure = model::solve_path(kinematics, path, request.start.q, joints);
    const double t3 = thread_cpu_us();
    if (failure) throw std::runtime_error("compute: solve_path: " + failure->error.message);
    planner_us.push_back(t1 - t0);
    ik_us.push_back(t3 - t2);
  }
  const double planner_p50 = percentile(planner_us, 0.5), ik_p50 = percentile(ik_us, 0.5);
  const double total = planner_p50 + ik_p50;
  return Json{{"duration_s", duration_s},
              {"points", points},
              {"planner_us", number(planner_p50, 1000)},
              {"ik_us", number(ik_p50, 1000)},
              {"total_us", number(total, 1000)},
              {"per_point_ns", number(total * 1e3 / static_cast<double>(points))}};
}

// ---------------------------------------------------------------- output

std::string cell(const Json& v, int decimals = 1) {
  if (!v.is_number()) return "-";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v.get<double>());
  return b;
}

void print_compute(const Json& c) {
  for (const char* which : {"lin_2s", "bench_goal"}) {
    std::printf("compute, %s (%s points): planner %s us + ik %s us = %s us\n", which,
                cell(c[which]["points"], 0).c_str(), cell(c[which]["planner_us"]).c_str(),
                cell(c[which]["ik_us"]).c_str(), cell(c[which]["total_us"]).c_str());
  }
  std::printf("goal: %s: %s\n", c["goal"].get<std::string>().c_str(),
              c["goal_met"].get<bool>() ? "met" : "NOT met");
}

void print_table(const Json& out) {
  std::printf("Cyclone DDS floor (two processes, listener echo, default loopback config):\n");
  for (const auto& f : out["floor_measurements"]) {
    std::printf("  before %-12s %d round trips: RTT p50 %s us, p99 %s us -> one-way %s us\n",
                f["before"].get<std::string>().c_str(), f["round_trips"].get<int>(),
                cell(f["rtt_p50_us"]).c_str(), cell(f["rtt_p99_us"]).c_str(),
                cell(f["one_way_us"], 2).c_str());
  }
  std::printf("  floor used for ratio_to_floor: %s us one-way\n\n",
              cell(out["floor_one_way_us"], 2).c_str());
  std::printf("%-12s %8s %6s %5s %5s %10s %10s %14s %14s %16s %8s\n", "deployment", "ready_s",
              "meas.", "lost", "fail", "e2e_p50", "e2e_p99", "goal>planner", "planner>ik",
              "ik>controller", "e2e/fl");
  for (const auto& [name, d] : out["deployments"].items()) {
    const auto& h = d["hop_p50_us"];
    std::printf("%-12s %8s %6d %5d %5d %10s %10s %14s %14s %16s %8s\n", name.c_str(),
                cell(d["launch_to_ready_s"], 3).c_str(), d["measured"].get<int>(),
                d["lost"].get<int>(), d["failed"].get<int>(), cell(d["e2e_p50_us"]).c_str(),
                cell(d["e2e_p99_us"]).c_str(), cell(h["goal_to_planner"]).c_str(),
                cell(h["planner_to_ik"]).c_str(), cell(h["ik_to_controller"]).c_str(),
                cell(d["e2e_ratio_to_floor"], 2).c_str());
  }
  std::printf("\nhop p50 / one-way floor, and transport (publish -> reception here) p50:\n");
  for (const auto& [name, d] : out["deployments"].items()) {
    const auto& r = d["hop_ratio_to_floor"];
    const auto& t = d["transport_us"];
    std::printf(
        "  %-12s hops %s / %s / %s x floor; transport cartesian %s, joint %s, motor %s us\n",
        name.c_str(), cell(r["goal_to_planner"]).c_str(), cell(r["planner_to_ik"]).c_str(),
        cell(r["ik_to_controller"]).c_str(), cell(t["cartesian_trajectory"]["p50"]).c_str(),
        cell(t["joint_trajectory"]["p50"]).c_str(), cell(t["motor_command"]["p50"]).c_str());
  }
  std::printf("\nratio_to_floor (per_service e2e p50 / (%d x one-way floor)): %s (goal: <= 2)\n",
              kStackHops, cell(out["ratio_to_floor"], 2).c_str());
  if (out.contains("spaced_floor")) {
    std::printf(
        "spaced floor (a ping every %s ms, as goals are spaced): one-way %s us; "
        "per_service e2e p50 / (%d x it) = %s\n",
        cell(out["spaced_floor"]["pause_ms"], 0).c_str(),
        cell(out["spaced_floor"]["one_way_us"], 2).c_str(), kStackHops,
        out.contains("ratio_to_spaced_floor") ? cell(out["ratio_to_spaced_floor"], 2).c_str()
                                              : "-");
  }
  for (const auto& [name, d] : out["deployments"].items()) {
    if (!d.contains("interleaved_spaced_floor")) continue;
    std::printf(
        "%-12s spaced floor pinged between its goals: one-way p50 %s us (%s pings); e2e p50 / "
        "(%d x it) = %s\n",
        name.c_str(), cell(d["interleaved_spaced_floor"]["one_way_p50_us"], 2).c_str(),
        cell(d["interleaved_spaced_floor"]["pings"], 0).c_str(), kStackHops,
        cell(d["e2e_ratio_to_interleaved_spaced_floor"], 2).c_str());
  }
  if (out.contains("interleaved_goal_met")) {
    std::printf("goal: %s: %s\n", out["interleaved_goal"].get<std::string>().c_str(),
                out["interleaved_goal_met"].get<bool>() ? "met" : "NOT met");
  }
  if (out["deployments"].contains("all_in_one")) {
    std::printf("all_in_one e2e p50: %s us\n",
                cell(out["deployments"]["all_in_one"]["e2e_p50_us"]).c_str());
  }
  print_compute(out["compute"]);
  for (const auto& [name, d] : out["deployments"].items()) {
    if (!d.contains("transport_ratio_to_interleaved_spaced_floor")) continue;
    std::printf("%-12s e2e p50 minus compute: %s us = %s x hops x spaced floor\n", name.c_str(),
                cell(d["e2e_minus_compute_p50_us"]).c_str(),
                cell(d["transport_ratio_to_interleaved_spaced_floor"], 2).c_str());
  }
  if (out.contains("all_in_one_goal_met")) {
    std::printf("goal: %s (%s us): %s\n", out["all_in_one_goal"].get<std::string>().c_str(),
                cell(out["all_in_one_bound_us"]).c_str(),
                out["all_in_one_goal_met"].get<bool>() ? "met" : "NOT met");
  }
  if (out.contains("secure_ratio")) {
    std::printf(
        "secure_ratio (per_service_secure e2e p50 / per_service e2e p50): %s (goal: <= 1.3)\n",
        cell(out["secure_ratio"], 2).c_str());
  }
}

int run(Options o) {
  const Paths paths = find_paths();
  if (o.secure) {
    if (std::find(o.deployments.begin(), o.deployments.end(), "per_service") ==
        o.deployments.end()) {
      o.deployments.insert(o.deployments.begin(), "per_service");
    }
    const auto plain = std::find(o.deployments.begin(), o.deployments.end(), "per_service");
    o.deployments.insert(plain + 1, "per_service_secure");
  }
  for (const auto& name : o.deployments) {
    if (name.empty() || name.find_first_of("/.") != std::string::npos ||
        !fs::exists(paths.source / "deploy" / (name + ".pbtxt"))) {
      std::cerr << "bench_latency: no deployment '" << name << "' in "
                << (paths.source / "deploy").string() << "\n";
      return 1;
    }
  }
  // The stages' compute, on the robot the deployments run.
  const config::RobotConfig robot =
      config::load_deployment(paths.source / "deploy" / "per_service.pbtxt").robots.at(kRobot);
  Json compute{{"lin_2s", measure_compute(robot, kComputeGoalDuration)},
               {"bench_goal", measure_compute(robot, kMoveDuration)}};
  const double compute_2s = compute["lin_2s"]["total_us"].get<double>();
  const double compute_goal = compute["bench_goal"]["total_us"].get<double>();
  compute["goal"] = "a 2 s LIN goal (201 points) costs <= 100 us of planner + ik compute";
  compute["goal_met"] = compute_2s <= kComputeGoalUs;
  compute["method"] =
      "MotionPlanner::plan and model::solve_path in this process, thread CPU time, median of " +
      std::to_string(kComputeRepeats) +
      " alternating runs: warm caches, where a service's one goal after a pause runs cold";
  if (!o.json && !o.compute_only) {
    std::cerr << "compute: 2 s LIN goal " << compute_2s << " us, bench goal " << compute_goal
              << " us (planner + ik)\n";
  }
  if (o.compute_only) {
    if (o.json) std::cout << Json{{"compute", compute}}.dump() << std::endl;
    if (!o.json) print_compute(compute);
    return 0;
  }
  // Signals first, before any thread exists (DDS's included).
  runtime::StopSource stop;
  runtime::SignalStopper signals(stop);
  const double limit = o.time_limit_s > 0
                           ? o.time_limit_s
                           : 300.0 + 2.0 * o.goals * static_cast<double>(o.deployments.size());
  Watchdog watchdog(std::chrono::seconds(static_cast<int64_t>(limit)));
  const Abort abort{stop, watchdog};

  runtime::DomainClaim claim;
  uint32_t domain = 0;
  if (o.domain) {
    domain = *o.domain;
    if (!claim.try_claim(domain)) {
      std::cerr << "bench_latency: domain " << domain
                << " is taken by a test run; using it anyway\n";
    }
  } else {
    claim = runtime::DomainClaim::first_free(200, 229);
    domain = *claim.id();
  }

  dds::Participant participant{dds::DomainOptions(domain)};
  // A secure deployment runs on a domain of its own: Cyclone takes one
  // DDS-Security identity per process and domain, and this process is
  // plain on `domain` (the floor's echo, the plain deployments).
  runtime::DomainClaim secure_claim;
  std::unique_ptr<dds::Participant> secure_participant;
  fs::path keystore;
  if (!o.json) std::cerr << "bench_latency: domain " << domain << "\n";
  // The machine is shared: the floor is measured again right before each deployment, and
  // each deployment's ratios use the floor measured next to it.
  auto floor_json = [](const Floor& f) {
    return Json{{"one_way_us", number(f.one_way_us, 1000)},
                {"rtt_p50_us", number(f.rtt_p50_us)},
                {"rtt_p99_us", number(f.rtt_p99_us)},
                {"round_trips", f.round_trips},
                {"pings_resent", f.resent}};
  };
  // The stack's goals are spaced (each waits for the previous one to end), so
  // its hops wake idle receivers; this floor pays the same wake-up. Reported
  // beside the back-to-back floor, which the ratio uses.
  const Floor spaced_floor =
      measure_floor(participant, paths, kSpacedRoundTrips, abort, kSpacedFloorPause);
  if (!o.json) {
    std::cerr << "spaced floor (" << kSpacedFloorPause.count() << " ms pauses): RTT p50 "
              << spaced_floor.rtt_p50_us << " us over " << spaced_floor.round_trips
              << " round trips\n";
  }
  Json deployments = Json::object();
  Json floor_measurements = Json::array();
  std::optional<Floor> main_floor;
  uint64_t next_id = random_base();
  for (const auto& name : o.deployments) {
    const Floor floor = measure_floor(participant, paths, o.round_trips, abort);
    if (!o.json) {
      std::cerr << "floor before " << name << ": RTT p50 " << floor.rtt_p50_us << " us over "
                << floor.round_trips << " round trips\n";
    }
    floor_measurements.push_back(floor_json(floor));
    floor_measurements.back()["before"] = name;
    if (!main_floor || name == "per_service") main_floor = floor;
    const config::LoadedDeployment loaded =
        config::load_deployment(paths.source / "deploy" / (name + ".pbtxt"));
    if (loaded.proto.has_security()) {
      if (!secure_participant) {
        secure_claim = runtime::DomainClaim::first_free(200, 229);
        keystore = paths.logs / ("keystore-" + std::to_string(*secure_claim.id()));
        const auto report = launch::init_security(keystore, loaded, *secure_claim.id(), {});
        if (!report.problems.empty()) throw std::runtime_error(report.problems.front());
        dds::DomainOptions secure(*secure_claim.id());
        secure.security = security::Keystore(keystore).files(launch::kOperator);
        secure_participant = std::make_unique<dds::Participant>(secure);
        if (!o.json) {
          std::cerr << "bench_latency: secure deployments on domain " << *secure_claim.id()
                    << ", keystore " << keystore.string() << "\n";
        }
      }
      deployments[name] = run_deployment(*secure_participant, paths, name, o.goals, next_id, floor,
                                         abort, false, keystore);
    } else {
      deployments[name] =
          run_deployment(participant, paths, name, o.goals, next_id, floor, abort, false);
    }
    deployments[name]["floor_one_way_us"] = number(floor.one_way_us, 1000);
  }

  Json out;
  out["floor_one_way_us"] = number(main_floor->one_way_us, 1000);
  out["floor_rtt_p50_us"] = number(main_floor->rtt_p50_us);
  out["floor_rtt_p99_us"] = number(main_floor->rtt_p99_us);
  out["floor_round_trips"] = main_floor->round_trips;
  out["floor_method"] =
      "two processes, reliable 'request' QoS, listener echo replying in its callback, "
      "default loopback config; one-way = RTT p50 / 2; measured right before each "
      "deployment, the top-level one before per_service";
  out["floor_measurements"] = floor_measurements;
  out["spaced_floor"] = floor_json(spaced_floor);
  out["spaced_floor"]["pause_ms"] = kSpacedFloorPause.count();
  if (deployments.contains("per_service") && deployments["per_service"]["e2e_p50_us"].is_number()) {
    out["ratio_to_spaced_floor"] = number(deployments["per_service"]["e2e_p50_us"].get<double>() /
                                          (kStackHops * spaced_floor.one_way_us));
  }
  out["goals"] = o.goals;
  out["domain"] = domain;
  out["deployments"] = deployments;
  if (deployments.contains("per_service") && deployments["per_service"]["e2e_p50_us"].is_number()) {
    out["ratio_to_floor"] = number(deployments["per_service"]["e2e_p50_us"].get<double>() /
                                   (kStackHops * main_floor->one_way_us));
  } else {
    out["ratio_to_floor"] = nullptr;
  }
  out["ratio_definition"] = "per_service e2e p50 / (hops x floor_one_way_us), hops = 3";
  // Issue 18's transport goal: against the spaced floor measured between the
  // goals themselves.
  if (deployments.contains("per_service") &&
      deployments["per_service"]["e2e_ratio_to_interleaved_spaced_floor"].is_number()) {
    const double r =
        deployments["per_service"]["e2e_ratio_to_interleaved_spaced_floor"].get<double>();
    out["ratio_to_interleaved_spaced_floor"] = r;
    out["interleaved_goal"] =
        "per_service e2e p50 <= 1.3 x hops x the one-way spaced floor pinged between its goals";
    out["interleaved_goal_met"] = r <= 1.3;
  }
  // Transport alone: the e2e minus the stages' compute for the bench's goal.
  for (auto it = out["deployments"].begin(); it != out["deployments"].end(); ++it) {
    Json& d = it.value();
    if (!d["e2e_p50_us"].is_number() ||
        !d["interleaved_spaced_floor"]["one_way_p50_us"].is_number()) {
      continue;
    }
    const double spaced = d["interleaved_spaced_floor"]["one_way_p50_us"].get<double>();
    const double e2e = d["e2e_p50_us"].get<double>();
    d["e2e_minus_compute_p50_us"] = number(e2e - compute_goal);
    d["transport_ratio_to_interleaved_spaced_floor"] =
        number((e2e - compute_goal) / (kStackHops * spaced), 1000);
  }
  out["compute"] = compute;
  // The all_in_one goal: one spaced hop + the compute + 50 us.
  if (deployments.contains("all_in_one") && deployments["all_in_one"]["e2e_p50_us"].is_number() &&
      deployments["all_in_one"]["interleaved_spaced_floor"]["one_way_p50_us"].is_number()) {
    const auto& d = deployments["all_in_one"];
    const double bound =
        d["interleaved_spaced_floor"]["one_way_p50_us"].get<double>() + compute_goal + 50.0;
    out["all_in_one_bound_us"] = number(bound);
    out["all_in_one_goal"] =
        "all_in_one e2e p50 <= one spaced hop (pinged between its goals) + the bench goal's "
        "compute + 50 us";
    out["all_in_one_goal_met"] = d["e2e_p50_us"].get<double>() <= bound;
  }
  if (deployments.contains("per_service_secure") && deployments.contains("per_service") &&
      deployments["per_service_secure"]["e2e_p50_us"].is_number() &&
      deployments["per_service"]["e2e_p50_us"].is_number()) {
    const double plain = deployments["per_service"]["e2e_p50_us"].get<double>();
    const double secure = deployments["per_service_secure"]["e2e_p50_us"].get<double>();
    out["secure_ratio"] = number(secure / plain);
    out["secure_ratio_definition"] =
        "per_service_secure e2e p50 / per_service e2e p50, same run (goal: <= 1.3)";
  }
  if (o.json) {
    std::cout << out.dump() << std::endl;
  } else {
    print_table(out);
  }
  return 0;
}

}  // namespace
}  // namespace armstack::bench

int main(int argc, char** argv) {
  // Everything inside the try, option setup included: nothing escapes main.
  try {
    armstack::bench::program_name() = "bench_latency";
    int code = 0;
    const auto options = armstack::bench::parse(argc, argv, code);
    if (!options) return code;
    if (options->echo_domain) return armstack::bench::run_echo(*options->echo_domain);
    return armstack::bench::run(*options);
  } catch (const std::exception& e) {
    std::cerr << "bench_latency: " << e.what() << "\n";
    return 2;
  }
}
