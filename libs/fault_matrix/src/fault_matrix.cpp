#include "armstack/fault_matrix/fault_matrix.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/topic.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/recover.hpp"
#include "armstack/runtime/child_process.hpp"
#include "armstack/runtime/topics.hpp"

namespace armstack::fault_matrix {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
namespace topics = runtime::topics;

constexpr size_t kJoints = 3;  // arm3r
// deploy/robots/arm3r.pbtxt keeps the defaults.
constexpr auto kCommandTimeout = 100ms;  // a driver without commands brakes
constexpr auto kStateTimeout = 200ms;    // a controller without joint states brakes
// Planner, controller, CLI: a stage without health this long is lost.
constexpr auto kStageTimeout = 1000ms;

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// A client command (`armstack goal|program ... --wait --json`) as a child
// whose output goes to a file; stopped by its PID.
class Client {
 public:
  Client(const std::vector<std::string>& argv, const std::filesystem::path& log) : log_(log) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    pid_ = runtime::spawn({argv, {}, fd, fd});
    if (fd >= 0) ::close(fd);
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;
  ~Client() {
    if (!exit_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  std::optional<int> poll() {
    int status = 0;
    if (!exit_ && ::waitpid(pid_, &status, WNOHANG) == pid_) exit_ = runtime::exit_code(status);
    return exit_;
  }
  [[nodiscard]] std::string output() const {
    std::ifstream in(log_);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> exit_;
};

// What the bus shows, polled from the scenario's thread.
class Observer {
 public:
  explicit Observer(uint32_t domain)
      : participant_(dds::DomainOptions{domain, {}}),
        statuses_(participant_, topics::name("arm3r", topics::kGoalStatus), dds::profile("status")),
        states_(participant_, topics::name("arm3r", topics::kJointState), dds::profile("state")),
        commands_(participant_, topics::name("arm3r", topics::kMotorCommand),
                  dds::in_partitions(dds::profile("control"), dds::every_partition())) {}

  struct Status {
    uint64_t id;
    armstack_GoalState state;
    std::string stage, text;
    Clock::time_point at;
  };

  // Joint j is safe once braked, or commanded to brake or to a resting reference.
  void poll() {
    const auto now = Clock::now();
    statuses_.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
      statuses.push_back({s.goal_id, s.state, s.stage, s.text, now});
    });
    states_.take_each([&](const armstack_JointState& s, const dds_sample_info_t&) {
      if (s.joint >= kJoints) return;
      if (s.braked) mark_safe(s.joint, now);
      // Motion after the resume, by the instants the states describe: a
      // driver catching up on the time it was stopped publishes the past.
      if (resume_ns != 0 && s.stamp.source_time_ns >= resume_ns) {
        auto& base = resumed_position[s.joint];
        if (!base) base = s.position_rad;
        moved_after_resume = std::max(moved_after_resume, std::abs(s.position_rad - *base));
      }
    });
    commands_.take_each([&](const armstack_MotorCommand& c, const dds_sample_info_t&) {
      if (c.joint >= kJoints) return;
      if (c.brake || c.reference_velocity == 0.0) mark_safe(c.joint, now);
    });
  }
  void arm() {
    poll();
    safe_at.fill(std::nullopt);
  }
  [[nodiscard]] std::optional<Clock::time_point> all_safe() const {
    Clock::time_point last{};
    for (const auto& s : safe_at) {
      if (!s) return std::nullopt;
      last = std::max(last, *s);
    }
    return last;
  }

  std::vector<Status> statuses;
  std::array<std::optional<Clock::time_point>, kJoints> safe_at{};
  int64_t resume_ns = 0;  // wall clock; 0 until a frozen process is resumed
  std::array<std::optional<double>, kJoints> resumed_position{};
  double moved_after_resume = 0;

 private:
  void mark_safe(uint32_t joint, Clock::time_point at) {
    if (!safe_at[joint]) safe_at[joint] = at;
  }
  dds::Participant participant_;
  dds::Reader<armstack_GoalStatus> statuses_;
  dds::Reader<armstack_JointState> states_;
  dds::Reader<armstack_MotorCommand> commands_;
};

// The recordings of a logger scenario: after a kill, two files (the killed
// logger's, which recover() must bring back up to its open chunk, and the
// restarted logger's next one); after a freeze, the one file records on.
// Called once the deployment has stopped, so every file is complete.
void inspect_recordings(const std::filesystem::path& dir, int64_t fault_wall_ns, Fault fault,
                        Result& r) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) r.recordings.push_back(f.filename().string());
  const size_t expected = fault == Fault::kill ? 2 : 1;
  if (files.size() != expected) {
    r.recording_error = "expected " + std::to_string(expected) + " recording(s), found " +
                        std::to_string(files.size());
    return;
  }
  try {
    const auto recovered = dir / "killed.recovered";
    if (fault == Fault::kill) {
      const auto report = log::recover(files.front().string(), recovered.string());
      if (report.messages_kept == 0) {
        r.recording_error = "nothing recovered from " + files.front().filename().string();
        return;
      }
    }
    if (fault == Fault::kill) {
      const log::McapReader reader(recovered.string());
      const auto end = static_cast<int64_t>(reader.statistics().message_end_time);
      r.recording_lost_ms = static_cast<double>(fault_wall_ns - end) * 1e-6;
      std::filesystem::remove(recovered);
    } else {
      // Frozen for 2 s, then recording on to the stop.
      const log::McapReader reader(files.front().string());
      const auto end = static_cast<int64_t>(reader.statistics().message_end_time);
      if (end < fault_wall_ns + 3'000'000'000) {
        r.recording_error = "nothing recorded after the resume";
      }
    }
  } catch (const std::exception& e) {
    r.recording_error = e.what();
  }
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string Scenario::name() const {
  const char* f = fault == Fault::kill ? "kill" : fault == Fault::freeze ? "freeze" : "crash_loop";
  const char* m = moment == Moment::idle ? "idle" : moment == Moment::lin_move ? "lin" : "program";
  return deployment + "_" + target + "_" + f + "_" + m;
}

double safe_bound_ms(const Scenario& scenario) {
  return 2 * ms(scenario.detect);
}

double recording_loss_bound_ms() {
  return 500 + 500;
}

double status_bound_ms(const Scenario& scenario) {
  // Twice the stage timeout and room for a busy host's scheduling. When the
  // whole deployment is gone, the client waits four stage timeouts: a
  // silence of everything may be its own starvation.
  const double detect =
      scenario.deployment == "all_in_one" ? 4 * ms(kStageTimeout) : 2 * ms(kStageTimeout);
  return detect + 500;
}

std::vector<Scenario> standard_matrix() {
  using F = Fault;
  using M = Moment;
  return {
      {"per_service", "controller", F::kill, M::lin_move, "the controller stopped answering",
       kCommandTimeout},
      {"per_service", "controller", F::freeze, M::lin_move, "the controller stopped answering",
       kCommandTimeout},
      {"per_service", "controller", F::kill, M::idle, "", kCommandTimeout},
      {"per_service", "controller", F::kill, M::program, "the controller stopped answering",
       kCommandTimeout},
      {"per_service", "controller", F::crash_loop, M::idle, "", kCommandTimeout},
      {"per_service", "ik", F::kill, M::lin_move, "the ik service stopped answering",
       kStageTimeout},
      {"per_service", "ik", F::freeze, M::lin_move, "the ik service stopped answering",
       kStageTimeout},
      {"per_service", "planner", F::kill, M::lin_move, "the planner stopped answering",
       kStageTimeout},
      {"per_service", "planner", F::freeze, M::lin_move, "the planner stopped answering",
       kStageTimeout},
      {"per_service", "motor_driver", F::kill, M::lin_move, "the motor driver stopped answering",
       kStateTimeout},
      {"per_service", "motor_driver", F::freeze, M::lin_move, "the motor driver stopped answering",
       kStateTimeout},
      {"per_service", "gripper", F::kill, M::program, "the gripper stopped answering",
       kStageTimeout},
      // One joint's process of several: the other joints are brought to a
      // controlled stop, so their references rest a stop's length after
      // the detection; bounded by twice the stage timeout.
      {"per_joint", "controller_j1", F::kill, M::lin_move,
       "the controller of joint 1 stopped answering", kStageTimeout},
      {"per_joint", "driver_j1", F::kill, M::lin_move, "the motor driver stopped answering",
       kStageTimeout},
      {"all_in_one", "arm3r", F::kill, M::lin_move, "the planner stopped answering", kStageTimeout},
      // Every other stage frozen and crash-looping too.
      {"per_service", "gripper", F::freeze, M::program, "the gripper stopped answering",
       kStageTimeout},
      {"per_service", "ik", F::crash_loop, M::idle, "", kStageTimeout},
      {"per_service", "planner", F::crash_loop, M::idle, "", kStageTimeout},
      {"per_service", "motor_driver", F::crash_loop, M::idle, "", kStateTimeout},
      // The logger is off the control path: the move goes on; a killed
      // logger loses at most its open chunk and its restart writes a new file.
      {"per_service_logged", "logger", F::kill, M::lin_move, "", kStageTimeout, true},
      {"per_service_logged", "logger", F::freeze, M::lin_move, "", kStageTimeout, true},
  };
}

Result run(const Scenario& s, uint32_t domain, const Paths& paths) {
  Result r;
  std::filesystem::create_directories(paths.work_dir);
  const auto log_path = paths.work_dir / "launch.log";
  auto log = std::make_shared<std::ofstream>(log_path);
  const auto deployment =
      config::load_deployment(paths.source_dir / "deploy" / (s.deployment + ".pbtxt"));
  launch::SupervisorOptions options;
  options.domain = domain;
  options.bin_dir = paths.bin_dir;
  const auto recordings = paths.work_dir / "recordings";
  std::filesystem::remove_all(recordings);
  std::filesystem::create_directories(recordings);
  options.env["ARMSTACK_RECORD_DIR"] = recordings.string();
  options.on_line = [log](const std::string& who, const std::string& line) {
    *log << "[" << who << "] " << line << std::endl;
  };
  launch::Supervisor supervisor(deployment, options);
  int64_t fault_wall_ns = 0;
  const auto finish = [&] {
    (void)supervisor.stop();
    // The logger's files are complete once it has stopped.
    if (s.target == "logger" && fault_wall_ns != 0) {
      inspect_recordings(recordings, fault_wall_ns, s.fault, r);
    }
    log->flush();
    r.log = slurp(log_path);
    return r;
  };
  supervisor.start();
  if (!supervisor.wait_ready(30s)) {
    r.setup_error = "the deployment did not become ready within 30 s";
    return finish();
  }
  Observer bus(domain);
  // The supervisor keeps working (restarts, output) while the bus is watched.
  const auto watch = [&](Clock::duration d) {
    const auto until = Clock::now() + d;
    do {
      supervisor.poll(0ms);
      bus.poll();
      std::this_thread::sleep_for(1ms);
    } while (Clock::now() < until);
  };
  const auto cli = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = {(paths.bin_dir / "armstack").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.insert(argv.end(), {"--robot", "arm3r", "--domain", std::to_string(domain)});
    return argv;
  };
  std::unique_ptr<Client> client;
  if (s.moment == Moment::lin_move) {
    client = std::make_unique<Client>(
        cli({"goal", "--xyz", "0.3", "-0.2", "0.45", "--duration", "3.0", "--wait", "--json"}),
        paths.work_dir / "client.log");
  } else if (s.moment == Moment::program) {
    client = std::make_unique<Client>(
        cli({"program", "run", (paths.source_dir / "deploy/programs/pick_and_place.pbtxt").string(),
             "--wait", "--json"}),
        paths.work_dir / "client.log");
  }
  // The moment: 1 s into the move, or the program's gripper step.
  std::optional<uint64_t> faulted;
  if (client) {
    const auto deadline = Clock::now() + 30s;
    while (!faulted && Clock::now() < deadline && !client->poll()) {
      watch(5ms);
      for (const auto& st : bus.statuses) {
        if (st.state != armstack_GOAL_EXECUTING) continue;
        if ((s.moment == Moment::lin_move && st.stage == "controller") ||
            (s.moment == Moment::program && st.stage == "planner" &&
             st.text.find("step 4/") != std::string::npos)) {
          faulted = st.id;
        }
      }
    }
    if (!faulted) {
      r.setup_error = "the moment to fault never came: " + client->output();
      return finish();
    }
    if (s.moment == Moment::lin_move) watch(1s);
  } else {
    watch(500ms);
  }
  bus.arm();
  const size_t statuses_before = bus.statuses.size();
  const auto fault_at = Clock::now();
  fault_wall_ns = dds_time();
  // Recovery: when the killed process runs and is ready again.
  const auto track_restart = [&] {
    if (s.fault != Fault::kill || r.restart_ms) return;
    const auto p = supervisor.process(s.target);
    if (p.restarts >= 1 && p.pid > 0 && p.ready) r.restart_ms = ms(Clock::now() - fault_at);
  };
  const auto track_client = [&] {
    track_restart();
    if (client && !r.status_ms && client->poll()) {
      r.status_ms = ms(Clock::now() - fault_at);
      r.client_exit = *client->poll();
    }
  };
  const auto watch_client = [&](Clock::duration d) {
    const auto until = Clock::now() + d;
    while (Clock::now() < until) {
      watch(1ms);
      track_client();
    }
  };
  supervisor.signal(s.target, s.fault == Fault::freeze ? SIGSTOP : SIGKILL);
  if (s.fault == Fault::crash_loop) {
    // Killed again as soon as each restart runs, until the supervisor gives up.
    uint32_t killed = 1;
    const auto deadline = Clock::now() + 30s;
    while (Clock::now() < deadline) {
      watch(1ms);
      const auto p = supervisor.process(s.target);
      if (p.gave_up) break;
      if (p.pid > 0 && p.restarts >= killed) {
        supervisor.signal(s.target, SIGKILL);
        ++killed;
      }
    }
    r.gave_up = supervisor.process(s.target).gave_up;
  }
  watch_client(s.fault == Fault::freeze ? 2s : 3s);
  if (s.fault == Fault::freeze) {
    bus.resume_ns = dds_time();
    supervisor.signal(s.target, SIGCONT);
    watch_client(1500ms);
    r.moved_after_resume_rad = bus.moved_after_resume;
  }
  const auto client_deadline = Clock::now() + 15s;
  while (client && !r.status_ms && Clock::now() < client_deadline) watch_client(5ms);
  if (const auto safe = bus.all_safe()) r.safe_ms = ms(*safe - fault_at);
  if (client && r.status_ms) {
    const std::string out = client->output();
    const auto brace = out.rfind("\n{");
    try {
      const auto j = nlohmann::json::parse(brace == std::string::npos ? out : out.substr(brace));
      r.final_state = j.value("state", "");
      r.final_reason = j.value("reason", "");
      r.final_stage = j.value("stage", "");
      r.final_text = j.value("text", "");
    } catch (const nlohmann::json::exception&) {
      r.final_text = out;
    }
  }
  if (faulted) {
    for (size_t i = statuses_before; i < bus.statuses.size(); ++i) {
      const auto& st = bus.statuses[i];
      if (st.id != *faulted) continue;
      if (!r.detect_ms &&
          (st.state == armstack_GOAL_ABORTED || st.state == armstack_GOAL_REJECTED)) {
        r.detect_ms = ms(st.at - fault_at);
      }
      if (st.state == armstack_GOAL_SUCCEEDED) r.stale_success = true;
    }
  }
  // Recovery: a killed process runs and is ready again; then the next goal.
  if (s.fault == Fault::kill && !r.restart_ms) {
    if (supervisor.wait_restarted(s.target, 1, 30s)) r.restart_ms = ms(Clock::now() - fault_at);
  }
  {
    std::vector<std::string> args = {"goal",       "--xyz", "0.35",   "0.2",   "0.5",
                                     "--duration", "1.0",   "--wait", "--json"};
    // After a crash loop the deployment stays short of a service: the goal
    // must be refused promptly with the reason, not hang.
    if (s.fault == Fault::crash_loop) args.insert(args.end(), {"--ready-timeout", "3"});
    Client next(cli(args), paths.work_dir / "next_goal.log");
    const auto deadline = Clock::now() + 60s;
    while (!next.poll() && Clock::now() < deadline) watch(5ms);
    r.next_goal_output = next.output();
    r.next_goal_ok = next.poll() == 0;
  }
  return finish();
}

}  // namespace armstack::fault_matrix
