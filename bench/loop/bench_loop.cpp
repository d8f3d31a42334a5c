// bench_loop: how steadily the stack's 1 kHz loops keep time, and what they cost.
//
// Per phase ("idle", then "loaded" with one busy process spinning for the whole
// phase, i.e. the other core of a 2-core machine), this runs the arm3r chain a
// process per service under the supervisor (launch::chain_deployment; the motor
// driver and controller with `--realtime auto`: SCHED_FIFO and locked memory
// when the system allows, the planner and ik idle) on a private domain, waits
// until every process is ready (the controller holding the arm), and runs it
// for --seconds. At the end
// it reads each loop's statistics from its last health sample (cumulative since
// the loop started: period p50/p99/max, |period - nominal| p99/max, overruns) and
// the CPU time of each process from /proc (utime + stime over the phase).
//
// Peer: in the same phase, a bare loop (this executable, `--bare-loop`: the same
// FixedRateLoop and real-time setup, no DDS, no work) measures what the OS gives a
// 1 kHz thread here. ratio = controller jitter p99 / bare jitter p99.
//
// Tracking through stalls: then, for each stall setting (none, and stalls of
// 5-20, 30-60 and 50-90 ms three times a second injected into both the motor
// driver's and the controller's loops, ARMSTACK_INJECT_STALLS), --tracking-runs
// times: the whole chain (driver, controller with --control-log, ik, planner)
// on a private domain, the LIN move (0.35, 0.25, 0.55) m in 2 s sent with
// `armstack goal`, and its Cartesian tracking error (RMS and largest) from the
// control log. A bare loop runs beside each move: what the host did to a 1 kHz
// thread meanwhile (its jitter p99 and its longest period).
//
// Rounds: --rounds times (idle, loaded), alternated, so that drift in the host hits
// every phase; the goal takes each loop's median ratio over the rounds and its
// overruns summed over them against the bare loop's.
//
// Usage: bench_loop [--json] [--seconds N] [--rounds N] [--tracking-runs N] [--domain D]
#include <fcntl.h>
#include <sched.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "armstack/bench/support.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/launch/chain.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/realtime.hpp"
#include "armstack/runtime/stop.hpp"
#include "armstack/services/control_log.hpp"

namespace armstack::bench {
namespace {

struct Options {
  bool json = false;
  int seconds = 20;
  int rounds = 3;  // idle and loaded phases, alternated; the ratios are medians over rounds
  int tracking_runs = 3;
  std::optional<uint32_t> domain;
  int bare_loop_seconds = 0;  // hidden: be the bare loop
  int burn_seconds = 0;       // hidden: spin a core
};

Json loop_json(const runtime::LoopStatistics& s) {
  return Json{{"period_us",
               {{"p50", number(s.period_p50_us)},
                {"p99", number(s.period_p99_us)},
                {"max", number(s.period_max_us)}}},
              {"jitter_us", {{"p99", number(s.jitter_p99_us)}, {"max", number(s.jitter_max_us)}}},
              {"overruns", s.overruns},
              {"iterations", s.iterations}};
}

// The peer: a 1 kHz loop that does nothing, set up like the services' loops.
int run_bare_loop(int seconds) {
  const bool locked = runtime::lock_process_memory().granted;
  const bool fifo = runtime::make_thread_realtime(runtime::kLoopPriority).granted;
  runtime::FixedRateLoop loop(1000.0);
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  while (Clock::now() < end) loop.wait_next();
  Json out = loop_json(loop.statistics());
  out["sched_fifo"] = fifo;
  out["memory_locked"] = locked;
  std::cout << out.dump() << std::endl;
  return 0;
}

int run_burn(int seconds) {
  const auto end = Clock::now() + std::chrono::seconds(seconds);
  volatile uint64_t x = 0;
  while (Clock::now() < end) {
    for (int i = 0; i < 100000; ++i) x = x + 1;
  }
  return 0;
}

// utime + stime of a process, seconds.
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return std::nan("");
  const auto paren = line.rfind(')');
  std::istringstream fields(line.substr(paren + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; fields >> field; ++i) {  // field 3 is the state
    if (i == 14) utime = std::stod(field);
    if (i == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// Threads of `pid` running under SCHED_FIFO.
int fifo_threads(pid_t pid) {
  int count = 0;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    const auto tid = static_cast<pid_t>(std::stol(task.path().filename().string()));
    if (sched_getscheduler(tid) == SCHED_FIFO) ++count;
  }
  return count;
}

pid_t start(const std::vector<std::string>& argv, const fs::path& log,
            const std::map<std::string, std::string>& env = {}) {
  const int fd = ::open(log.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create " + log.string());
  const pid_t pid = runtime::spawn({argv, env, fd, fd});
  ::close(fd);
  return pid;
}

// The arm3r chain under the supervisor, each process's output in
// <logs>/<tag>-<process>.log; the driver and controller with --realtime auto.
class Chain {
 public:
  Chain(const Paths& paths, uint32_t domain, const std::string& tag,
        const std::map<std::string, std::string>& env, const fs::path& control_log = {})
      : logs_(paths.logs), tag_(tag) {
    launch::ChainSpec spec;
    spec.robot_path = (paths.source / "deploy/robots/arm3r.pbtxt").string();
    spec.max_restarts = 0;  // a process that dies ends the run (reported)
    spec.arguments["motor_driver"] = {"--realtime", "auto"};
    spec.arguments["controller"] = {"--realtime", "auto"};
    if (!control_log.empty()) {
      spec.arguments["controller"].insert(spec.arguments["controller"].end(),
                                          {"--control-log", control_log.string()});
    }
    deployment_ = launch::chain_deployment(spec, logs_ / (tag_ + "-deployment.pbtxt"));
    for (const auto& p : deployment_.processes) fs::remove(log_path(p.name));
    fs::remove(log_path("launch"));
    launch::SupervisorOptions options;
    options.domain = domain;
    options.bin_dir = paths.bin;
    options.env = env;
    options.on_line = [this](const std::string& who, const std::string& line) {
      std::ofstream(log_path(who), std::ios::app) << line << "\n";
    };
    supervisor_ = std::make_unique<launch::BackgroundSupervisor>(deployment_, options);
  }
  Chain(const Chain&) = delete;
  Chain& operator=(const Chain&) = delete;
  ~Chain() { (void)stop(); }

  bool wait_ready(std::chrono::seconds timeout, const runtime::StopSource& stop) {
    return supervisor_->wait_ready(timeout, &stop);
  }
  pid_t pid(const std::string& process) {
    return supervisor_->with([&](launch::Supervisor& s) { return s.process(process).pid; });
  }
  // One process (the controller: flushes its control log).
  int stop_process(const std::string& process) {
    return supervisor_->with([&](launch::Supervisor& s) { return s.stop_process(process); });
  }
  // 0 when every process stopped cleanly.
  int stop() { return supervisor_ ? supervisor_->stop() : 0; }
  [[nodiscard]] fs::path log_path(const std::string& process) const {
    return logs_ / (tag_ + "-" + process + ".log");
  }

 private:
  fs::path logs_;
  std::string tag_;
  config::LoadedDeployment deployment_;
  std::unique_ptr<launch::BackgroundSupervisor> supervisor_;
};

Json run_phase(const std::string& phase, const Options& o, uint32_t domain, const Paths& paths,
               const runtime::StopSource& stop) {
  fs::create_directories(paths.logs);
  const std::string seconds = std::to_string(o.seconds);
  std::optional<Child> burner;
  if (phase == "loaded") {
    burner.emplace(start({paths.self.string(), "--burn", std::to_string(o.seconds + 30)},
                         paths.logs / "loop-burn.log"),
                   "burner");
  }
  Chain chain(paths, domain, "loop-" + phase, {});
  if (!chain.wait_ready(30s, stop)) {
    throw std::runtime_error("the chain was not ready within 30 s (see " + paths.logs.string() +
                             "/loop-" + phase + "-*.log)");
  }
  const pid_t controller = chain.pid("controller");
  const pid_t driver = chain.pid("motor_driver");
  dds::Participant participant(dds::DomainOptions{domain, {}});
  runtime::HealthMonitor health(participant, "arm3r");
  const fs::path bare_out = paths.logs / ("loop-" + phase + "-bare.json");
  Child bare(start({paths.self.string(), "--bare-loop", seconds}, bare_out), "bare loop");
  const double cpu0_controller = cpu_seconds(controller);
  const double cpu0_driver = cpu_seconds(driver);
  const auto t0 = Clock::now();
  if (!o.json) std::cerr << "[" << phase << "] running " << o.seconds << " s\n";
  while (Clock::now() - t0 < std::chrono::seconds(o.seconds) && !stop.stop_requested()) {
    std::this_thread::sleep_for(100ms);
    health.update();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu_controller = cpu_seconds(controller) - cpu0_controller;
  const double cpu_driver = cpu_seconds(driver) - cpu0_driver;
  const int fifo_controller = fifo_threads(controller);
  const int fifo_driver = fifo_threads(driver);
  // The last health sample (10 Hz) of each loop.
  std::this_thread::sleep_for(150ms);
  health.update();
  Json out = Json::object();
  const size_t joints = 3;
  for (const auto& [key, e] : health.entries()) {
    if (e.service != "controller" && e.service != "motor_driver") continue;
    if (e.instance != static_cast<uint32_t>(e.service == "controller" ? controller : driver)) {
      continue;
    }
    const bool is_controller = e.service == "controller";
    Json loop = loop_json(e.loop);
    const double cpu = (is_controller ? cpu_controller : cpu_driver) / wall * 100.0;
    loop["cpu_percent"] = number(cpu);
    loop["cpu_percent_per_joint"] = number(cpu / static_cast<double>(joints));
    loop["sched_fifo_threads"] = is_controller ? fifo_controller : fifo_driver;
    out[e.service] = loop;
  }
  // The bare loop started a little later and ends by itself; its destructor
  // would stop it by PID if it hung.
  const auto bare_deadline = Clock::now() + 10s;
  while (!bare.poll() && Clock::now() < bare_deadline) std::this_thread::sleep_for(10ms);
  std::ifstream bare_in(bare_out);
  std::string bare_line;
  if (std::getline(bare_in, bare_line) && !bare_line.empty()) {
    out["bare_loop"] = Json::parse(bare_line);
  }
  if (chain.stop() != 0) {
    std::cerr << "bench_loop: a service did not stop cleanly (see " << paths.logs.string() << ")\n";
  }
  if (burner) (void)burner->stop(2s);
  return out;
}

struct StallSetting {
  std::string name;
  int min_ms = 0, max_ms = 0;  // 0: no stalls
};

// One LIN move through the whole chain under `setting`; seeds differ per run.
Json tracking_run(const StallSetting& setting, int run, uint32_t domain, const Paths& paths) {
  const std::string robot_file = (paths.source / "deploy/robots/arm3r.pbtxt").string();
  const std::string d = std::to_string(domain);
  const std::string tag = "track-" + std::to_string(setting.max_ms) + "-" + std::to_string(run);
  std::map<std::string, std::string> env{{"ARMSTACK_INJECT_STALLS", ""}};
  if (setting.max_ms > 0) {
    const std::string length =
        std::to_string(setting.min_ms) + "-" + std::to_string(setting.max_ms) + "ms@3hz/seed=";
    env["ARMSTACK_INJECT_STALLS"] = "motor_driver:" + length + std::to_string(2 * run + 1) +
                                    ",controller:" + length + std::to_string(2 * run + 2);
  }
  const fs::path control_log = paths.logs / (tag + "-control.csv");
  Chain chain(paths, domain, tag, env, control_log);
  Child bare(start({paths.self.string(), "--bare-loop", "6"}, paths.logs / (tag + "-bare.json")),
             "bare loop");
  const fs::path goal_out = paths.logs / (tag + "-goal.json");
  Child goal(start({(paths.bin / "armstack").string(), "goal", "--robot", robot_file, "--domain", d,
                    "--xyz", "0.35", "0.25", "0.55", "--duration", "2.0", "--wait", "--json"},
                   goal_out),
             "armstack goal", 1s);
  const auto deadline = Clock::now() + 60s;
  while (!goal.poll() && Clock::now() < deadline) std::this_thread::sleep_for(20ms);
  const int goal_exit = goal.stop(1s);
  // Stopping the controller flushes its log.
  (void)chain.stop_process("controller");
  (void)chain.stop();
  const auto bare_deadline = Clock::now() + 10s;
  while (!bare.poll() && Clock::now() < bare_deadline) std::this_thread::sleep_for(10ms);
  Json out;
  out["goal_exit_code"] = goal_exit;
  std::ifstream goal_in(goal_out);
  std::string text((std::istreambuf_iterator<char>(goal_in)), std::istreambuf_iterator<char>());
  const auto brace = text.rfind("\n{");
  const Json result =
      Json::parse(brace == std::string::npos ? text : text.substr(brace + 1), nullptr, false);
  out["goal_state"] = result.is_object() ? result.value("state", "?") : "no answer";
  const services::TrackingError e =
      services::tracking_error(control_log.string(), config::load_robot(robot_file));
  out["rms_mm"] = number(e.rms_m * 1e3, 1e4);
  out["max_mm"] = number(e.max_m * 1e3, 1e4);
  out["ticks"] = e.rows;
  std::ifstream bare_in(paths.logs / (tag + "-bare.json"));
  std::string bare_line;
  if (std::getline(bare_in, bare_line) && !bare_line.empty()) {
    const Json b = Json::parse(bare_line, nullptr, false);
    if (b.is_object()) {
      out["bare_jitter_p99_us"] = b["jitter_us"]["p99"];
      out["bare_period_max_us"] = b["period_us"]["max"];
    }
  }
  return out;
}

Json run_tracking(const Options& o, uint32_t domain, const Paths& paths,
                  const runtime::StopSource& stop) {
  Json out = Json::object();
  for (const StallSetting& setting :
       {StallSetting{"none"}, StallSetting{"5-20 ms", 5, 20}, StallSetting{"30-60 ms", 30, 60},
        StallSetting{"50-90 ms", 50, 90}}) {
    if (!o.json) std::cerr << "[tracking] stalls " << setting.name << "\n";
    Json runs = Json::array();
    std::vector<double> rms, max, bare_p99, bare_max;
    int succeeded = 0;
    for (int run = 0; run < o.tracking_runs && !stop.stop_requested(); ++run) {
      Json r = tracking_run(setting, run, domain, paths);
      if (r["goal_state"] == "succeeded") ++succeeded;
      rms.push_back(r["rms_mm"].is_number() ? r["rms_mm"].get<double>() : std::nan(""));
      max.push_back(r["max_mm"].is_number() ? r["max_mm"].get<double>() : std::nan(""));
      bare_p99.push_back(r.value("bare_jitter_p99_us", std::nan("")));
      bare_max.push_back(r.value("bare_period_max_us", std::nan("")));
      runs.push_back(std::move(r));
    }
    const auto worst = [](const std::vector<double>& v) {
      return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
    };
    out[setting.name] = Json{
        {"stalls",
         setting.max_ms == 0 ? "none" : setting.name + ", 3 per second, driver and controller"},
        {"goals_succeeded", succeeded},
        {"runs", runs.size()},
        {"rms_mm_median", number(percentile(rms, 0.5), 1e4)},
        {"max_mm_median", number(percentile(max, 0.5), 1e4)},
        {"max_mm_worst", number(worst(max), 1e4)},
        {"bare_jitter_p99_us_median", number(percentile(bare_p99, 0.5))},
        {"bare_period_max_us_worst", number(worst(bare_max))},
        {"each_run", runs}};
  }
  return out;
}

double at(const Json& j, std::initializer_list<const char*> path) {
  const Json* p = &j;
  for (const char* k : path) {
    if (!p->contains(k)) return std::nan("");
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : std::nan("");
}

void print_table(const Json& out) {
  std::printf("%-8s %-13s %9s %9s %9s %11s %11s %9s %8s %6s\n", "phase", "loop", "p50 us", "p99 us",
              "max us", "jitter p99", "jitter max", "overruns", "cpu %", "fifo");
  for (const auto& [phase, loops] : out["phases"].items()) {
    for (const auto& [name, l] : loops.items()) {
      std::printf("%-8s %-13s %9.1f %9.1f %9.1f %11.1f %11.1f %9.0f %8.2f %6s\n", phase.c_str(),
                  name.c_str(), at(l, {"period_us", "p50"}), at(l, {"period_us", "p99"}),
                  at(l, {"period_us", "max"}), at(l, {"jitter_us", "p99"}),
                  at(l, {"jitter_us", "max"}), at(l, {"overruns"}), at(l, {"cpu_percent"}),
                  l.contains("sched_fifo_threads")
                      ? std::to_string(l["sched_fifo_threads"].get<int>()).c_str()
                      : (l.value("sched_fifo", false) ? "yes" : "no"));
    }
  }
  std::printf(
      "\ngoal: controller and driver jitter p99 <= 1.1 x the bare loop's, overruns <= 1.1 x "
      "its: %s\n",
      out["goal_met"].get<bool>() ? "met" : "NOT met");
  for (const auto& [phase, loops] : out["phases"].items()) {
    for (const char* loop : {"controller", "motor_driver"}) {
      if (!loops.contains(loop)) continue;
      std::string each;
      if (loops[loop].contains("jitter_p99_ratio_each_round")) {
        for (const auto& r : loops[loop]["jitter_p99_ratio_each_round"]) {
          char b[32];
          std::snprintf(b, sizeof b, "%s%.2f", each.empty() ? "" : " ", r.get<double>());
          each += b;
        }
      }
      std::printf(
          "  %-7s %-13s jitter p99 / bare %.2f (median; rounds: %s), overruns %.0f vs bare %.0f "
          "(all rounds)\n",
          phase.c_str(), loop, at(loops[loop], {"jitter_p99_ratio_to_bare"}), each.c_str(),
          at(loops[loop], {"overruns_all_rounds"}), at(loops[loop], {"bare_overruns_all_rounds"}));
    }
  }
  if (!out.contains("tracking")) return;
  std::printf("\nLIN move (0.35, 0.25, 0.55) m in 2 s, stalls in driver and controller:\n");
  std::printf("%-10s %9s %11s %12s %11s %16s %18s\n", "stalls", "succeeded", "RMS mm (p50)",
              "largest (p50)", "largest max", "bare jitter p99", "bare longest period");
  for (const auto& [name, t] : out["tracking"].items()) {
    std::printf("%-10s %5d/%-3d %11.4f %12.4f %11.4f %13.1f us %15.1f us\n", name.c_str(),
                t["goals_succeeded"].get<int>(), static_cast<int>(t["runs"].get<size_t>()),
                at(t, {"rms_mm_median"}), at(t, {"max_mm_median"}), at(t, {"max_mm_worst"}),
                at(t, {"bare_jitter_p99_us_median"}), at(t, {"bare_period_max_us_worst"}));
  }
}

int run(const Options& o) {
  const Paths paths = find_paths();
  runtime::StopSource stop;
  runtime::SignalStopper signals(stop);
  runtime::DomainClaim claim;
  if (!o.domain) claim = runtime::DomainClaim::first_free(150, 229);
  const uint32_t domain = o.domain.value_or(claim.id().value_or(0));
  Json out;
  out["seconds"] = o.seconds;
  out["rate_hz"] = 1000;
  out["method"] =
      "controller and motor driver of the arm3r chain, a process per service under the "
      "supervisor (--realtime auto; planner and ik idle), statistics from their last health "
      "sample; jitter = |period - 1000 us|; cpu from /proc utime+stime; "
      "bare_loop = the same FixedRateLoop with no DDS and no work, run alongside as the peer";
  // Each ratio compares p99s of a few tens of us that a single phase moves
  // by a few us: rounds of (idle, loaded) alternate, and the goal takes the
  // median ratio over the rounds and the overruns summed over them.
  Json rounds = Json::array();
  std::map<std::string, std::vector<double>> ratios;  // "phase/loop" -> ratio per round
  std::map<std::string, double> overruns, bare_overruns;
  for (int r = 0; r < o.rounds && !stop.stop_requested(); ++r) {
    Json round = Json::object();
    for (const std::string phase : {"idle", "loaded"}) {
      round[phase] = run_phase(phase, o, domain, paths, stop);
      for (const char* loop : {"controller", "motor_driver"}) {
        const std::string key = phase + "/" + loop;
        const Json& l = round[phase].contains(loop) ? round[phase][loop] : Json::object();
        const double jitter = at(l, {"jitter_us", "p99"});
        const double bare = at(round[phase], {"bare_loop", "jitter_us", "p99"});
        // Relative to the bare loop beside it: the host's own wake-up
        // latency and stalls are not the loop's.
        const double ratio = std::isfinite(jitter) && std::isfinite(bare) && bare > 0
                                 ? jitter / bare
                                 : std::numeric_limits<double>::infinity();
        round[phase][loop]["jitter_p99_ratio_to_bare"] = number(ratio, 1000);
        ratios[key].push_back(ratio);
        overruns[key] += at(l, {"overruns"});
        bare_overruns[key] += at(round[phase], {"bare_loop", "overruns"});
      }
      if (stop.stop_requested()) break;
    }
    rounds.push_back(round);
  }
  // The summary: the last round's figures, with the goal's medians and sums.
  Json phases = rounds.empty() ? Json::object() : rounds.back();
  bool met = !rounds.empty();
  for (const auto& [key, v] : ratios) {
    const std::string phase = key.substr(0, key.find('/')), loop = key.substr(key.find('/') + 1);
    // An unmeasured round is an infinite ratio here, so it counts against the goal.
    const double ratio = median(v);
    Json& l = phases[phase][loop];
    l["jitter_p99_ratio_to_bare"] = number(ratio, 1000);
    l["jitter_p99_ratio_each_round"] = v;  // in round order
    l["overruns_all_rounds"] = overruns[key];
    l["bare_overruns_all_rounds"] = bare_overruns[key];
    const bool loop_met = std::isfinite(ratio) && ratio <= 1.1 && std::isfinite(overruns[key]) &&
                          overruns[key] <= std::ceil(1.1 * bare_overruns[key]);
    l["goal_met"] = loop_met;
    met = met && loop_met;
  }
  out["rounds"] = rounds;
  out["round_count"] = rounds.size();
  out["phases"] = phases;
  out["goal"] =
      "jitter p99 <= 1.1 x the bare loop's (median of the rounds' ratios) and overruns <= 1.1 x "
      "the bare loop's (summed over the rounds, rounded up), controller and motor_driver, both "
      "phases";
  out["goal_met"] = met;
  if (o.tracking_runs > 0 && !stop.stop_requested()) {
    out["tracking"] = run_tracking(o, domain, paths, stop);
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

namespace {

int run_command_line(int argc, char** argv) {
  armstack::bench::program_name() = "bench_loop";
  armstack::bench::Options o;
  CLI::App app(
      "bench_loop: 1 kHz loop period jitter and CPU, idle and with the other core loaded; "
      "tracking of a LIN move with and without injected stalls");
  app.add_flag("--json", o.json, "one JSON object on stdout");
  app.add_option("--seconds", o.seconds, "length of each phase (default 20)")
      ->check(CLI::Range(1, 3600));
  app.add_option("--rounds", o.rounds,
                 "rounds of (idle, loaded) phases; the goal uses the median ratio (default 3)")
      ->check(CLI::Range(1, 100));
  app.add_option("--tracking-runs", o.tracking_runs,
                 "LIN moves per stall setting for the tracking table (default 3; 0: none)")
      ->check(CLI::Range(0, 100));
  uint32_t domain = 0;
  auto* domain_option = app.add_option("--domain", domain, "DDS domain (default: a free one)");
  app.add_option("--bare-loop", o.bare_loop_seconds)->group("");
  app.add_option("--burn", o.burn_seconds)->group("");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (*domain_option) o.domain = domain;
  if (o.bare_loop_seconds > 0) return armstack::bench::run_bare_loop(o.bare_loop_seconds);
  if (o.burn_seconds > 0) return armstack::bench::run_burn(o.burn_seconds);
  return armstack::bench::run(o);
}

}  // namespace

int main(int argc, char** argv) {
  // Everything inside the try, option setup included: nothing escapes main.
  try {
    return run_command_line(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_loop: " << e.what() << "\n";
    return 1;
  }
}
