// bench_loop: how steadily the stack's 1 kHz loops keep time, and what they cost.
//
// Per phase ("idle", then "loaded" with one busy process spinning for the whole
// phase, i.e. the other core of a 2-core machine), this starts an arm3r motor
// driver and controller as separate processes (`--realtime auto`: SCHED_FIFO and
// locked memory when the system allows) on a private domain, waits until the
// controller is ready (holding the arm), and runs them for --seconds. At the end
// it reads each loop's statistics from its last health sample (cumulative since
// the loop started: period p50/p99/max, |period - nominal| p99/max, overruns) and
// the CPU time of each process from /proc (utime + stime over the phase).
//
// Peer: in the same phase, a bare loop (this executable, `--bare-loop`: the same
// FixedRateLoop and real-time setup, no DDS, no work) measures what the OS gives a
// 1 kHz thread here. ratio = controller jitter p99 / bare jitter p99.
//
// Usage: bench_loop [--json] [--seconds N] [--domain D]
#include <fcntl.h>
#include <sched.h>

#include <CLI/CLI.hpp>
#include <map>
#include <sstream>

#include "armstack/bench/support.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/runtime/fixed_rate_loop.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/realtime.hpp"
#include "armstack/runtime/stop.hpp"

namespace armstack::bench {
namespace {

struct Options {
  bool json = false;
  int seconds = 60;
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

Json run_phase(const std::string& phase, const Options& o, uint32_t domain, const Paths& paths,
               const runtime::StopSource& stop) {
  fs::create_directories(paths.logs);
  const std::string robot = (paths.source / "deploy/robots/arm3r.pbtxt").string();
  const std::string d = std::to_string(domain);
  const std::string seconds = std::to_string(o.seconds);
  std::optional<Child> burner;
  if (phase == "loaded") {
    burner.emplace(start({paths.self.string(), "--burn", std::to_string(o.seconds + 30)},
                         paths.logs / "loop-burn.log"),
                   "burner");
  }
  Child driver(start({(paths.bin / "armstack_motor_driver").string(), "--robot", robot, "--domain",
                      d, "--realtime", "auto"},
                     paths.logs / ("loop-" + phase + "-motor_driver.log")),
               "motor_driver");
  Child controller(start({(paths.bin / "armstack_controller").string(), "--robot", robot,
                          "--domain", d, "--realtime", "auto"},
                         paths.logs / ("loop-" + phase + "-controller.log")),
                   "controller");
  dds::Participant participant(dds::DomainOptions{domain, {}});
  runtime::HealthMonitor health(participant, "arm3r");
  const auto ready_deadline = Clock::now() + 30s;
  while (!health.ready("controller")) {
    if (Clock::now() > ready_deadline || stop.stop_requested()) {
      throw std::runtime_error("the controller was not ready within 30 s (see " +
                               paths.logs.string() + "/loop-" + phase + "-controller.log)");
    }
    if (controller.poll() || driver.poll()) throw std::runtime_error("a service exited early");
    std::this_thread::sleep_for(20ms);
    health.update();
  }
  const fs::path bare_out = paths.logs / ("loop-" + phase + "-bare.json");
  Child bare(start({paths.self.string(), "--bare-loop", seconds}, bare_out), "bare loop");
  const double cpu0_controller = cpu_seconds(controller.pid());
  const double cpu0_driver = cpu_seconds(driver.pid());
  const auto t0 = Clock::now();
  if (!o.json) std::cerr << "[" << phase << "] running " << o.seconds << " s\n";
  while (Clock::now() - t0 < std::chrono::seconds(o.seconds) && !stop.stop_requested()) {
    std::this_thread::sleep_for(100ms);
    health.update();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu_controller = cpu_seconds(controller.pid()) - cpu0_controller;
  const double cpu_driver = cpu_seconds(driver.pid()) - cpu0_driver;
  const int fifo_controller = fifo_threads(controller.pid());
  const int fifo_driver = fifo_threads(driver.pid());
  // The last health sample (10 Hz) of each loop.
  std::this_thread::sleep_for(150ms);
  health.update();
  Json out = Json::object();
  const size_t joints = 3;
  for (const auto& [key, e] : health.entries()) {
    if (e.service != "controller" && e.service != "motor_driver") continue;
    if (e.instance !=
        static_cast<uint32_t>(e.service == "controller" ? controller.pid() : driver.pid())) {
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
  if (controller.stop(5s) != 0 || driver.stop(5s) != 0) {
    std::cerr << "bench_loop: a service did not stop cleanly (see " << paths.logs.string() << ")\n";
  }
  if (burner) (void)burner->stop(2s);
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
  std::printf("\ngoal: p99 jitter < 50 us and no overrun for the controller and driver: %s\n",
              out["goal_met"].get<bool>() ? "met" : "NOT met");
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
      "controller and motor driver as separate processes (arm3r, --realtime auto), statistics "
      "from their last health sample; jitter = |period - 1000 us|; cpu from /proc utime+stime; "
      "bare_loop = the same FixedRateLoop with no DDS and no work, run alongside as the peer";
  Json phases = Json::object();
  bool met = true;
  for (const std::string phase : {"idle", "loaded"}) {
    phases[phase] = run_phase(phase, o, domain, paths, stop);
    for (const char* loop : {"controller", "motor_driver"}) {
      const Json& l = phases[phase].contains(loop) ? phases[phase][loop] : Json::object();
      const double jitter = at(l, {"jitter_us", "p99"});
      met = met && std::isfinite(jitter) && jitter < 50.0 && at(l, {"overruns"}) == 0;
      const double bare = at(phases[phase], {"bare_loop", "jitter_us", "p99"});
      if (std::isfinite(jitter) && std::isfinite(bare) && bare > 0) {
        phases[phase][loop]["jitter_p99_ratio_to_bare"] = number(jitter / bare);
      }
    }
    if (stop.stop_requested()) break;
  }
  out["phases"] = phases;
  out["goal"] = "p99 jitter < 50 us, no overrun (controller and motor_driver, both phases)";
  out["goal_met"] = met;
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
  CLI::App app("bench_loop: 1 kHz loop period jitter and CPU, idle and with the other core loaded");
  app.add_flag("--json", o.json, "one JSON object on stdout");
  app.add_option("--seconds", o.seconds, "length of each phase (default 60)")
      ->check(CLI::Range(1, 3600));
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
