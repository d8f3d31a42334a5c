// armstack replay: republish a recorded MCAP log on DDS with its timing.
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "armstack/replay/replayer.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {
namespace {

std::atomic<int> g_signal{0};
// The terminal state to restore, also from the signal handler (tcsetattr is
// async-signal-safe), so an interrupted replay never leaves a raw terminal.
struct termios g_saved_termios;
std::atomic<bool> g_raw{false};

void on_signal(int sig) {
  if (g_raw.load()) (void)tcsetattr(STDIN_FILENO, TCSANOW, &g_saved_termios);
  g_signal.store(sig);
}

// Raw (non-canonical, no echo) stdin while alive; signals still work (ISIG).
class RawTerminal {
 public:
  RawTerminal() {
    if (tcgetattr(STDIN_FILENO, &g_saved_termios) != 0) return;
    struct termios raw = g_saved_termios;
    raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);
    raw.c_cc[VMIN] = 0;
    raw.c_cc[VTIME] = 0;
    if (tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0) g_raw.store(true);
  }
  ~RawTerminal() {
    if (g_raw.exchange(false)) (void)tcsetattr(STDIN_FILENO, TCSANOW, &g_saved_termios);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;
};

void draw_bar(const replay::ReplayProgress& p) {
  const double fraction = p.duration_s > 0
                              ? std::min(1.0, p.position_s / p.duration_s)
                              : (p.total ? double(p.published) / double(p.total) : 0.0);
  constexpr int kWidth = 30;
  const auto filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string bar(static_cast<size_t>(filled), '#');
  bar.resize(kWidth, '-');
  std::fprintf(stderr, "\r[%s] %7.2f/%.2f s %3.0f%%  %llu/%llu msgs%s%s\033[K", bar.c_str(),
               p.position_s, p.duration_s, fraction * 100.0,
               static_cast<unsigned long long>(p.published),
               static_cast<unsigned long long>(p.total),
               p.pass > 1 ? ("  pass " + std::to_string(p.pass)).c_str() : "",
               p.paused ? "  PAUSED (space: resume, s: step, q: quit)" : "");
  std::fflush(stderr);
}

}  // namespace

Run add_replay_command(CLI::App& app) {
  auto options = std::make_shared<replay::ReplayOptions>();
  auto remaps = std::make_shared<std::vector<std::string>>();
  auto dds_config = std::make_shared<std::string>();
  auto wait_s = std::make_shared<double>(1.0);
  if (const char* env = std::getenv("ARMSTACK_DOMAIN")) {
    options->domain = static_cast<uint32_t>(std::strtoul(env, nullptr, 10));
  }
  app.add_option("file", options->file, "MCAP log (armstack record)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--rate", options->rate, "speed factor (2 = twice as fast)")->check(positive());
  app.add_flag("--loop", options->loop, "start over at the end until stopped");
  app.add_option("--topics", options->include, "replay only topics matching this regex");
  app.add_option("--exclude", options->exclude, "skip topics matching this regex");
  app.add_option("--start", options->start_s, "start S seconds after the first message")
      ->check(non_negative());
  app.add_option("--end", options->end_s, "stop S seconds after the first message")
      ->check(non_negative());
  app.add_option("--remap", *remaps, "FROM:TO topic prefix rename, e.g. arm3r/:arm3r_replay/");
  app.add_option("--domain", options->domain, "DDS domain id (default: $ARMSTACK_DOMAIN or 0)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--dds-config", *dds_config,
                 "Cyclone DDS XML config (default: built-in loopback config)")
      ->check(CLI::ExistingFile);
  app.add_option("--wait", *wait_s, "wait up to S seconds for readers before starting")
      ->check(non_negative());
  app.add_flag("--paused", options->start_paused, "start paused (step with 's' on a terminal)");
  auto security = std::make_shared<SecurityOptions>();
  add_security_options(app, *security);
  auto spin_us = std::make_shared<double>(0.0);
  app.add_option("--spin-us", *spin_us,
                 "busy-wait the last N us before each message instead of sleeping (CPU for "
                 "timing on a host with late wake-ups; default 0)")
      ->check(CLI::Range(0.0, 10000.0));
  return [options, remaps, dds_config, wait_s, spin_us, security]() -> int {
    options->security = identity_files(*security, launch::kReplayer);
    options->spin = std::chrono::nanoseconds(static_cast<int64_t>(*spin_us * 1e3));
    for (const std::string& r : *remaps) options->remaps.push_back(replay::parse_remap(r));
    if (!dds_config->empty()) {
      std::ifstream in(*dds_config);
      std::ostringstream text;
      text << in.rdbuf();
      options->dds_config = text.str();
    }
    options->wait_for_readers = std::chrono::nanoseconds(static_cast<int64_t>(*wait_s * 1e9));
    replay::Replayer replayer(*options);
    for (const std::string& s : replayer.skipped()) std::cerr << "replay: skipping " << s << "\n";
    for (const auto& c : replayer.channels()) {
      std::cerr << "replay: " << c.recorded_topic;
      if (c.topic != c.recorded_topic) std::cerr << " -> " << c.topic;
      std::cerr << " (" << c.type_name << ", " << c.messages << " messages)\n";
    }
    if (replayer.channels().empty()) {
      std::cerr << "replay: nothing to replay\n";
      return kFailure;
    }

    struct sigaction sa {};
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    struct sigaction old_int {
    }, old_term{};
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);

    // Keys and the bar only on a terminal; otherwise just watch for signals.
    const bool interactive = isatty(STDIN_FILENO) && isatty(STDERR_FILENO);
    std::optional<RawTerminal> terminal;
    if (interactive) terminal.emplace();
    std::atomic<bool> done{false};
    std::thread ui([&] {
      while (!done.load()) {
        if (g_signal.load() != 0) replayer.stop();
        if (!interactive) {
          std::this_thread::sleep_for(std::chrono::milliseconds(20));
          continue;
        }
        struct pollfd pfd {
          STDIN_FILENO, POLLIN, 0
        };
        if (poll(&pfd, 1, 100) > 0 && (pfd.revents & POLLIN)) {
          char c = 0;
          if (read(STDIN_FILENO, &c, 1) == 1) {
            if (c == ' ') replayer.toggle_pause();
            if (c == 's' || c == 'S') replayer.step();
            if (c == 'q' || c == 'Q') replayer.stop();
          }
        }
        draw_bar(replayer.progress());
      }
    });
    const auto started = std::chrono::steady_clock::now();
    uint64_t published = 0;
    try {
      published = replayer.run();
    } catch (...) {
      done = true;
      ui.join();
      terminal.reset();
      throw;
    }
    done = true;
    ui.join();
    if (interactive) {
      draw_bar(replayer.progress());
      std::fputc('\n', stderr);
    }
    terminal.reset();
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    const double took =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    for (const std::string& topic : replayer.unmatched_at_start()) {
      std::cerr << "replay: warning: no reader of " << topic << " within --wait " << *wait_s
                << " s; its messages went out while nobody listened (give a late reader, such "
                   "as a recorder that looks up types, a longer --wait)\n";
    }
    std::cerr << "replay: " << published << " messages on " << replayer.channels().size()
              << " topics in " << took << " s" << (g_signal.load() ? " (interrupted)" : "") << "\n";
    uint64_t skipped = 0;
    for (const replay::SkippedMessages& s : replayer.undecodable()) {
      skipped += s.count;
      std::fprintf(stderr,
                   "replay: skipped %llu message(s) of %s whose key could not be read; the first, "
                   "at %.6f s into the log: %s\n",
                   static_cast<unsigned long long>(s.count), s.topic.c_str(), s.first_at_s,
                   s.first_error.c_str());
    }
    if (const replay::ReplayTiming t = replayer.timing(); t.messages > 0) {
      std::fprintf(stderr,
                   "replay: sent after their recorded time by p50 %.1f us, p99 %.1f us, max %.1f "
                   "us (%llu messages)\n",
                   t.late_p50_us, t.late_p99_us, t.late_max_us,
                   static_cast<unsigned long long>(t.messages));
    }
    if (skipped > 0) {
      std::cerr << "replay: " << skipped
                << " message(s) were not replayed (see above); every other one was\n";
      return kFailure;
    }
    return kOk;
  };
}

}  // namespace armstack::cli
