#include "armstack/runtime/stall_injector.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace armstack::runtime {

namespace {

constexpr const char* kForm =
    "expected <loop>:<min>[-<max>]ms@<rate>hz[/seed=<n>], e.g. controller:5-20ms@3hz";

[[noreturn]] void fail(std::string_view rule, const std::string& what) {
  throw std::invalid_argument(std::string(kStallEnvironmentVariable) + ": rule '" +
                              std::string(rule) + "': " + what + "; " + kForm);
}

double number(std::string_view rule, std::string_view text, const char* what) {
  double value = 0;
  const auto* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value)) {
    fail(rule, std::string(what) + " '" + std::string(text) + "' is not a number");
  }
  return value;
}

bool strip_suffix(std::string_view& text, std::string_view suffix) {
  if (text.size() < suffix.size() || text.substr(text.size() - suffix.size()) != suffix) {
    return false;
  }
  text.remove_suffix(suffix.size());
  return true;
}

StallRule parse_rule(std::string_view rule) {
  StallRule out;
  const auto colon = rule.find(':');
  if (colon == std::string_view::npos || colon == 0) fail(rule, "no loop name before ':'");
  out.loop = std::string(rule.substr(0, colon));
  std::string_view rest = rule.substr(colon + 1);
  if (const auto slash = rest.find('/'); slash != std::string_view::npos) {
    std::string_view seed = rest.substr(slash + 1);
    rest = rest.substr(0, slash);
    if (seed.substr(0, 5) != "seed=") fail(rule, "after '/' only seed=<n> is allowed");
    seed.remove_prefix(5);
    const auto [ptr, ec] = std::from_chars(seed.data(), seed.data() + seed.size(), out.seed);
    if (seed.empty() || ec != std::errc{} || ptr != seed.data() + seed.size()) {
      fail(rule, "seed '" + std::string(seed) + "' is not an unsigned integer");
    }
  }
  const auto at = rest.find('@');
  if (at == std::string_view::npos) fail(rule, "no '@<rate>hz'");
  std::string_view length = rest.substr(0, at);
  std::string_view rate = rest.substr(at + 1);
  if (!strip_suffix(length, "ms")) fail(rule, "the stall length must end in 'ms'");
  if (!strip_suffix(rate, "hz") && !strip_suffix(rate, "Hz")) {
    fail(rule, "the rate must end in 'hz'");
  }
  if (const auto dash = length.find('-'); dash != std::string_view::npos) {
    out.min_ms = number(rule, length.substr(0, dash), "minimum length");
    out.max_ms = number(rule, length.substr(dash + 1), "maximum length");
  } else {
    out.min_ms = out.max_ms = number(rule, length, "length");
  }
  out.rate_hz = number(rule, rate, "rate");
  if (out.min_ms <= 0 || out.max_ms < out.min_ms || out.max_ms > 10'000) {
    fail(rule, "lengths must satisfy 0 < min <= max <= 10000 ms");
  }
  if (out.rate_hz <= 0 || out.rate_hz > 100) fail(rule, "the rate must be in (0, 100] hz");
  return out;
}

}  // namespace

std::vector<StallRule> parse_stall_rules(std::string_view text) {
  std::vector<StallRule> rules;
  while (!text.empty()) {
    const auto comma = text.find(',');
    std::string_view rule = text.substr(0, comma);
    while (!rule.empty() && std::isspace(static_cast<unsigned char>(rule.front()))) {
      rule.remove_prefix(1);
    }
    while (!rule.empty() && std::isspace(static_cast<unsigned char>(rule.back()))) {
      rule.remove_suffix(1);
    }
    if (!rule.empty()) rules.push_back(parse_rule(rule));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return rules;
}

StallInjector::StallInjector(const StallRule& rule) : rule_(rule), random_(rule.seed) {}

std::optional<StallInjector> StallInjector::from_environment(std::string_view loop_name) {
  const char* value = std::getenv(kStallEnvironmentVariable);
  if (value == nullptr || *value == '\0') return std::nullopt;
  const std::vector<StallRule> rules = parse_stall_rules(value);  // a bad value fails every loop
  if (loop_name.empty()) return std::nullopt;  // an unnamed loop is never stalled
  for (const StallRule& rule : rules) {
    if (rule.loop == "*" || rule.loop == loop_name) return StallInjector(rule);
  }
  return std::nullopt;
}

int64_t StallInjector::stall_due(int64_t now_ns) {
  std::exponential_distribution<double> gap_s(rule_.rate_hz);
  if (next_ns_ < 0) {
    next_ns_ = now_ns + std::llround(gap_s(random_) * 1e9);
    return 0;
  }
  if (now_ns < next_ns_) return 0;
  std::uniform_real_distribution<double> length_ms(rule_.min_ms, rule_.max_ms);
  const int64_t length_ns = std::llround(length_ms(random_) * 1e6);
  next_ns_ = now_ns + length_ns + std::llround(gap_s(random_) * 1e9);
  return length_ns;
}

std::string StallInjector::describe() const {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%.3g-%.3g ms stalls at %.3g per second (seed %llu)",
                rule_.min_ms, rule_.max_ms, rule_.rate_hz,
                static_cast<unsigned long long>(rule_.seed));
  return buffer;
}

}  // namespace armstack::runtime
