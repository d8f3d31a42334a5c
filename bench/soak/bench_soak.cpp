// bench_soak: per_service_logged under the supervisor (libs/launch) for N
// minutes, goals and programs sent in a loop with the command line a user
// runs (`armstack goal --wait`, `armstack program run --wait`), while every
// process's resident memory, open descriptors and CPU time are sampled once a
// second from /proc. Reports per process the growth after the warm-up (the
// mean of the last minute minus the mean of the first minute after it, and
// the least-squares slope per hour), the maximum, and the goals that failed.
//
// Usage: bench_soak [--minutes N] [--warmup-s S] [--json] [--domain D]
// Goal: zero failed goals and restarts, growth of anonymous memory (RssAnon:
// heap, stacks, buffers) under 1 MiB per process after the warm-up, no
// descriptor growth. Exit 0 when every goal holds. VmRSS and its
// file-backed part are reported beside it.
#include <dirent.h>
#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>

#include "armstack/bench/support.hpp"
#include "armstack/config/deployment.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/runtime/stop.hpp"

namespace {

using armstack::bench::Clock;
using armstack::bench::Json;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct Sample {
  double t_s = 0;       // since the start of the soak
  double rss_kib = 0;   // VmRSS = anonymous + file-backed (+ shared memory)
  double anon_kib = 0;  // RssAnon: heap, stacks, Cyclone's buffers: where a leak shows
  double file_kib = 0;  // RssFile: pages of the executable and libraries run so far
  double fds = 0;       // entries of /proc/PID/fd
  double cpu_s = 0;     // utime + stime
};

// One process's /proc figures now; nullopt when it is gone.
std::optional<Sample> sample(pid_t pid, double t_s) {
  Sample s;
  s.t_s = t_s;
  const std::string dir = "/proc/" + std::to_string(pid);
  std::ifstream status(dir + "/status");
  std::string line;
  bool have_rss = false;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      s.rss_kib = std::stod(line.substr(6));
      have_rss = true;
    } else if (line.rfind("RssAnon:", 0) == 0) {
      s.anon_kib = std::stod(line.substr(8));
    } else if (line.rfind("RssFile:", 0) == 0) {
      s.file_kib = std::stod(line.substr(8));
    }
  }
  if (!have_rss) return std::nullopt;
  if (DIR* d = ::opendir((dir + "/fd").c_str())) {
    while (const dirent* e = ::readdir(d)) {
      if (e->d_name[0] != '.') ++s.fds;
    }
    ::closedir(d);
  }
  std::ifstream stat(dir + "/stat");
  if (std::getline(stat, line)) {
    // Fields after the command's closing parenthesis: state is field 3,
    // utime and stime are fields 14 and 15.
    std::istringstream rest(line.substr(line.rfind(')') + 2));
    std::string field;
    double utime = 0, stime = 0;
    for (int i = 3; i <= 15 && rest >> field; ++i) {
      if (i == 14) utime = std::stod(field);
      if (i == 15) stime = std::stod(field);
    }
    s.cpu_s = (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
  }
  return s;
}

double mean(const std::vector<double>& v) {
  return v.empty() ? std::nan("")
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// Least-squares slope of y over t.
double slope(const std::vector<Sample>& s, double Sample::*y) {
  if (s.size() < 2) return std::nan("");
  double mt = 0, my = 0;
  for (const auto& x : s) mt += x.t_s, my += x.*y;
  mt /= static_cast<double>(s.size());
  my /= static_cast<double>(s.size());
  double num = 0, den = 0;
  for (const auto& x : s) {
    num += (x.t_s - mt) * (x.*y - my);
    den += (x.t_s - mt) * (x.t_s - mt);
  }
  return den > 0 ? num / den : std::nan("");
}

constexpr double kRssGrowthLimitKib = 1024;

// One process's samples after the warm-up, reduced to the report's figures;
// `ok` says whether they meet the goal.
Json reduce(const std::vector<Sample>& all, double warmup_s, bool& ok) {
  std::vector<Sample> s;
  for (const auto& x : all) {
    if (x.t_s >= warmup_s) s.push_back(x);
  }
  Json f;
  if (s.size() < 2) {
    f["error"] = "fewer than two samples after the warm-up";
    ok = false;
    return f;
  }
  const double first_t = s.front().t_s, last_t = s.back().t_s;
  using armstack::bench::number;
  // Growth of one figure: mean of the last minute minus the first minute
  // after the warm-up.
  const auto growth_of = [&](double Sample::*field) {
    std::vector<double> first, last;
    for (const auto& x : s) {
      if (x.t_s < first_t + 60) first.push_back(x.*field);
      if (x.t_s > last_t - 60) last.push_back(x.*field);
    }
    return mean(last) - mean(first);
  };
  double rss_max = 0, fd_max = 0, fd_min = 1e18;
  for (const auto& x : all) rss_max = std::max(rss_max, x.rss_kib);
  for (const auto& x : s) fd_max = std::max(fd_max, x.fds), fd_min = std::min(fd_min, x.fds);
  const double anon_growth = growth_of(&Sample::anon_kib);
  const double fd_growth = s.back().fds - s.front().fds;
  const double cpu = (s.back().cpu_s - s.front().cpu_s) / (last_t - first_t);
  f["rss_after_warmup_kib"] = number(s.front().rss_kib, 1);
  f["rss_last_kib"] = number(s.back().rss_kib, 1);
  f["rss_max_kib"] = number(rss_max, 1);
  f["rss_growth_kib"] = number(growth_of(&Sample::rss_kib), 1);
  f["rss_growth_kib_per_hour"] = number(slope(s, &Sample::rss_kib) * 3600, 1);
  f["anon_after_warmup_kib"] = number(s.front().anon_kib, 1);
  f["anon_growth_kib"] = number(anon_growth, 1);
  f["anon_growth_kib_per_hour"] = number(slope(s, &Sample::anon_kib) * 3600, 1);
  f["file_growth_kib"] = number(growth_of(&Sample::file_kib), 1);
  f["fds_after_warmup"] = s.front().fds;
  f["fds_last"] = s.back().fds;
  f["fds_max"] = fd_max;
  f["fds_min"] = fd_min;
  f["fd_growth"] = fd_growth;
  f["fd_growth_per_hour"] = number(slope(s, &Sample::fds) * 3600, 10);
  f["cpu_percent"] = number(100 * cpu, 10);
  // The shape of the growth (a plateau or a line): the mean of each minute.
  Json rss_by_minute = Json::array(), anon_by_minute = Json::array();
  for (size_t m = 0;; ++m) {
    std::vector<double> rss, anon;
    for (const auto& x : all) {
      if (x.t_s >= 60.0 * static_cast<double>(m) && x.t_s < 60.0 * static_cast<double>(m + 1)) {
        rss.push_back(x.rss_kib);
        anon.push_back(x.anon_kib);
      }
    }
    if (rss.empty()) break;
    rss_by_minute.push_back(number(mean(rss), 1));
    anon_by_minute.push_back(number(mean(anon), 1));
  }
  f["rss_kib_by_minute"] = rss_by_minute;
  f["anon_kib_by_minute"] = anon_by_minute;
  // A leak is anonymous memory; file-backed pages are library code faulted
  // in as new paths first run, bounded by the libraries' size.
  ok = anon_growth < kRssGrowthLimitKib && fd_growth <= 0;
  return f;
}

// A client command run to its end while the supervisor keeps polling.
int run_client(armstack::launch::Supervisor& supervisor, const std::vector<std::string>& argv,
               const fs::path& log, const std::function<void()>& each_poll,
               const armstack::runtime::StopSource& stop) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  armstack::bench::Child client(armstack::runtime::spawn({argv, {}, fd, fd}), "client");
  if (fd >= 0) ::close(fd);
  const auto deadline = Clock::now() + 60s;
  while (!client.poll() && Clock::now() < deadline && !stop.stop_requested()) {
    supervisor.poll(5ms);
    each_poll();
  }
  return client.poll().value_or(client.stop(1000ms));
}

}  // namespace

static int run(int argc, char** argv) {
  CLI::App app("per_service_logged soaked: memory, descriptors and CPU of every process");
  double minutes = 2;
  double warmup_s = -1;
  bool json = false;
  std::optional<uint32_t> domain;
  app.add_option("--minutes", minutes, "how long goals and programs are sent (default 2)")
      ->check(CLI::Range(0.5, 24 * 60.0));
  app.add_option("--warmup-s", warmup_s,
                 "samples before this are left out of the growth (default: a tenth of the run, "
                 "at least 30 s)");
  app.add_flag("--json", json, "print one JSON object");
  app.add_option("--domain", domain, "DDS domain (default: a free one)")
      ->check(CLI::Range(0u, 230u));
  CLI11_PARSE(app, argc, argv);
  // SIGINT/SIGTERM end the soak early and still stop every child and report.
  armstack::runtime::StopSource stop;
  armstack::runtime::SignalStopper stopper(stop);
  if (warmup_s < 0) warmup_s = std::max(30.0, minutes * 6);
  const auto paths = armstack::bench::find_paths();
  armstack::runtime::DomainClaim claim;
  if (!domain) claim = armstack::runtime::DomainClaim::first_free(150, 229);
  const uint32_t d = domain.value_or(claim.id().value_or(0));
  const fs::path work = paths.logs / "soak";
  fs::remove_all(work);
  fs::create_directories(work / "recordings");

  const auto deployment =
      armstack::config::load_deployment(paths.source / "deploy" / "per_service_logged.pbtxt");
  armstack::launch::SupervisorOptions options;
  options.domain = d;
  options.bin_dir = paths.bin;
  options.env["ARMSTACK_RECORD_DIR"] = (work / "recordings").string();
  auto launch_log = std::make_shared<std::ofstream>(work / "launch.log");
  options.on_line = [launch_log](const std::string& who, const std::string& line) {
    *launch_log << "[" << who << "] " << line << "\n";
  };
  armstack::launch::Supervisor supervisor(deployment, options);
  supervisor.start();
  if (!supervisor.wait_ready(60s, &stop)) {
    std::cerr << "bench_soak: per_service_logged did not become ready within 60 s; see "
              << (work / "launch.log") << "\n";
    return 1;
  }

  const auto start = Clock::now();
  const auto elapsed_s = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  std::map<std::string, std::vector<Sample>> samples;
  std::map<std::string, pid_t> pids;
  auto next_sample = start;
  const auto each_poll = [&] {
    if (Clock::now() < next_sample) return;
    next_sample += 1s;
    const double t = elapsed_s();
    for (const auto& p : supervisor.processes()) {
      if (p.pid <= 0) continue;
      pids[p.name] = p.pid;
      if (auto s = sample(p.pid, t)) samples[p.name].push_back(*s);
    }
  };
  const auto cli = [&](std::vector<std::string> args) {
    std::vector<std::string> a = {(paths.bin / "armstack").string()};
    a.insert(a.end(), args.begin(), args.end());
    a.insert(a.end(), {"--robot", "arm3r", "--domain", std::to_string(d)});
    return a;
  };
  const std::vector<std::vector<std::string>> work_items = {
      cli({"goal", "--xyz", "0.3", "-0.2", "0.45", "--duration", "1.0", "--wait"}),
      cli({"goal", "--xyz", "0.35", "0.2", "0.5", "--duration", "1.0", "--wait"}),
      cli({"program", "run", (paths.source / "deploy/programs/pick_and_place.pbtxt").string(),
           "--wait"}),
  };
  uint64_t goals_ok = 0, goals_failed = 0, programs_ok = 0, programs_failed = 0;
  std::vector<std::string> failures;
  const auto end = start + std::chrono::duration<double>(minutes * 60);
  auto next_progress = start + 60s;
  for (size_t i = 0; Clock::now() < end && !stop.stop_requested(); ++i) {
    const auto& item = work_items[i % work_items.size()];
    const bool program = item[1] == "program";
    const fs::path log = work / (program ? "program.log" : "goal.log");
    const int rc = run_client(supervisor, item, log, each_poll, stop);
    if (stop.stop_requested()) break;  // the interrupted client is no result
    if (rc == 0) {
      ++(program ? programs_ok : goals_ok);
    } else {
      ++(program ? programs_failed : goals_failed);
      std::ifstream in(log);
      std::ostringstream text;
      text << in.rdbuf();
      if (failures.size() < 10) {
        failures.push_back("at " + std::to_string(static_cast<int>(elapsed_s())) + " s, exit " +
                           std::to_string(rc) + ": " + text.str());
      }
      fs::copy_file(log, work / ("failed_" + std::to_string(i) + ".log"),
                    fs::copy_options::overwrite_existing);
    }
    if (!json && Clock::now() >= next_progress) {
      next_progress += 60s;
      std::fprintf(stderr, "%6.0f s  goals %llu ok %llu failed  programs %llu ok %llu failed\n",
                   elapsed_s(), static_cast<unsigned long long>(goals_ok),
                   static_cast<unsigned long long>(goals_failed),
                   static_cast<unsigned long long>(programs_ok),
                   static_cast<unsigned long long>(programs_failed));
    }
  }
  const double duration_s = elapsed_s();

  Json out;
  out["method"] =
      "per_service_logged under libs/launch on a private domain; 1 s LIN goals and "
      "pick_and_place programs in a loop through the armstack command line; /proc sampled each "
      "second (VmRSS, RssAnon, RssFile); growth = mean of the last minute minus the mean of the "
      "first minute after the "
      "warm-up, slope = least squares over the samples after the warm-up";
  out["minutes"] = armstack::bench::number(duration_s / 60, 100);
  out["interrupted"] = stop.stop_requested();
  out["warmup_s"] = warmup_s;
  out["goals_ok"] = goals_ok;
  out["goals_failed"] = goals_failed;
  out["programs_ok"] = programs_ok;
  out["programs_failed"] = programs_failed;
  out["failures"] = failures;
  bool ok = goals_failed == 0 && programs_failed == 0 && !stop.stop_requested();
  out["processes"] = Json::object();
  for (const auto& p : supervisor.processes()) {
    bool process_ok = true;
    auto f = reduce(samples[p.name], warmup_s, process_ok);
    f["pid"] = pids[p.name];
    f["restarts"] = p.restarts;
    ok = ok && process_ok && p.restarts == 0;
    out["processes"][p.name] = f;
  }
  uint64_t recorded_bytes = 0;
  for (const auto& e : fs::directory_iterator(work / "recordings")) {
    recorded_bytes += e.is_regular_file() ? e.file_size() : 0;
  }
  out["recorded_mib"] =
      armstack::bench::number(static_cast<double>(recorded_bytes) / 1048576.0, 10);
  out["rss_growth_limit_kib"] = kRssGrowthLimitKib;
  const int stop_rc = supervisor.stop();
  out["clean_stop"] = stop_rc == 0;
  ok = ok && stop_rc == 0;
  out["ok"] = ok;
  if (json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("%.1f min: goals %llu ok / %llu failed, programs %llu ok / %llu failed\n",
                duration_s / 60, static_cast<unsigned long long>(goals_ok),
                static_cast<unsigned long long>(goals_failed),
                static_cast<unsigned long long>(programs_ok),
                static_cast<unsigned long long>(programs_failed));
    std::printf("%-14s %10s %10s %12s %12s %12s %6s %6s %6s\n", "process", "rss KiB", "max KiB",
                "rss + KiB", "anon + KiB", "file + KiB", "fds", "fd +", "cpu %");
    for (const auto& [name, f] : out["processes"].items()) {
      const auto v = [&f](const char* key) { return f.value(key, Json()).dump(); };
      std::printf("%-14s %10s %10s %12s %12s %12s %6s %6s %6s\n", name.c_str(),
                  v("rss_last_kib").c_str(), v("rss_max_kib").c_str(), v("rss_growth_kib").c_str(),
                  v("anon_growth_kib").c_str(), v("file_growth_kib").c_str(), v("fds_last").c_str(),
                  v("fd_growth").c_str(), v("cpu_percent").c_str());
    }
    std::printf("%s\n", ok ? "ok" : "FAILED");
  }
  return ok ? 0 : 1;
}

int main(int argc, char** argv) {
  armstack::bench::program_name() = "bench_soak";
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_soak: " << e.what() << "\n";
    return 1;
  }
}
