// armstack plot: the figures of a recorded run (the controller's CSV log,
// "armstack control log v1") as SVG files plus an index.html with a summary.
//
// Figures: end-effector position, speed and acceleration (reference vs
// measured, through the robot's forward kinematics), joint angles and rates,
// motor torques (commanded vs applied), control signals (feed-forward,
// feedback, total, saturation) and tracking errors. Several logs (one per
// joint process) are merged on t_s.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "armstack/config/robot.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/plot/chart.hpp"
#include "armstack/plot/xml.hpp"
#include "commands.hpp"

namespace armstack::cli {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::string_view kMagic = "# armstack control log v1";

// A bad input; the message names the file (and line) and says what to do.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The per-joint columns, in log order.
enum Field { kQRef, kQdRef, kQddRef, kQ, kQd, kU, kFf, kFb, kSat, kTau, kFieldCount };
constexpr std::array<const char*, kFieldCount> kFieldNames = {
    "q_ref", "qd_ref", "qdd_ref", "q", "qd", "u", "ff", "fb", "sat", "tau"};

struct JointColumns {
  int joint = 0;
  std::array<std::vector<double>, kFieldCount> f;
};

struct LogFile {
  std::string path;
  std::string robot;
  int robot_line = 0;
  std::vector<int> joints;
  int joints_line = 0;
  double rate_hz = 0.0;
  std::vector<double> t;
  std::vector<int64_t> goal;
  std::vector<JointColumns> columns;  // in `joints` order
};

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return std::string(s.substr(b, e - b));
}

std::string where(const std::string& path, size_t line) {
  return path + ":" + std::to_string(line);
}

// A field and the 1-based character column where it starts.
struct CsvField {
  std::string_view text;
  size_t column;
};

std::vector<CsvField> split_csv(std::string_view line) {
  std::vector<CsvField> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t end = comma == std::string_view::npos ? line.size() : comma;
    out.push_back({line.substr(start, end - start), start + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

template <class T>
bool parse_number(std::string_view text, T& value) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  if (text.empty()) return false;
  if (text.front() == '+') text.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && ptr == text.data() + text.size();
}

LogFile read_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw PlotError(path + ": cannot open (" + std::strerror(errno) +
                    "); give the CSV log the controller wrote");
  }
  LogFile log;
  log.path = path;
  std::string line;
  size_t line_no = 0;
  if (!std::getline(in, line)) {
    throw PlotError(path + ": empty file; expected an armstack control log starting with '" +
                    std::string(kMagic) + "'");
  }
  ++line_no;
  if (trim(line) != kMagic) {
    throw PlotError(where(path, 1) + ": not an armstack control log: the first line must be '" +
                    std::string(kMagic) + "', found '" + trim(line).substr(0, 60) +
                    "'; give the CSV log the controller writes");
  }

  // Header comments, then the column names.
  bool have_rate = false;
  std::vector<CsvField> names;
  std::string header_line;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty()) continue;
    if (t[0] != '#') {
      header_line = line;
      names = split_csv(header_line);
      break;
    }
    const size_t colon = t.find(':');
    if (colon == std::string::npos) continue;  // a free comment
    const std::string key = trim(std::string_view(t).substr(1, colon - 1));
    const std::string value = trim(std::string_view(t).substr(colon + 1));
    if (key == "robot") {
      if (value.empty()) throw PlotError(where(path, line_no) + ": '# robot:' has no value");
      log.robot = value;
      log.robot_line = int(line_no);
    } else if (key == "joints") {
      log.joints_line = int(line_no);
      std::set<int> seen;
      for (const auto& f : split_csv(value)) {
        int j = -1;
        if (!parse_number(f.text, j) || j < 0) {
          throw PlotError(where(path, line_no) +
                          ": '# joints:' must list joint indices like "
                          "'0,1,2', found '" +
                          value + "'");
        }
        if (!seen.insert(j).second) {
          throw PlotError(where(path, line_no) + ": joint " + std::to_string(j) +
                          " is listed twice in '# joints:'");
        }
        log.joints.push_back(j);
      }
    } else if (key == "rate_hz") {
      if (!parse_number(std::string_view(value), log.rate_hz) || !(log.rate_hz > 0.0) ||
          !std::isfinite(log.rate_hz)) {
        throw PlotError(where(path, line_no) + ": '# rate_hz:' must be a positive number, found '" +
                        value + "'");
      }
      have_rate = true;
    }
  }
  const auto missing = [&](const char* what) {
    return PlotError(path + ": header line '# " + std::string(what) +
                     ": ...' missing before the column names; an armstack control log v1 starts "
                     "with '# armstack control log v1', '# robot:', '# joints:' and '# rate_hz:'");
  };
  if (log.robot.empty()) throw missing("robot");
  if (log.joints_line == 0) throw missing("joints");
  if (!have_rate) throw missing("rate_hz");
  if (names.empty()) throw PlotError(path + ": no column names after the header comments");
  const size_t header_no = line_no;

  // Map the column names.
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string name = trim(names[i].text);
    if (!index.emplace(name, i).second) {
      throw PlotError(where(path, header_no) + ":" + std::to_string(names[i].column) + ": column " +
                      name + " appears twice");
    }
  }
  const auto column_of = [&](const std::string& name) {
    const auto it = index.find(name);
    if (it == index.end()) {
      throw PlotError(where(path, header_no) + ": column " + name +
                      " missing (the '# joints:' line lists the joints whose q_ref_J ... tau_J "
                      "columns must follow t_s and goal_id)");
    }
    return it->second;
  };
  const size_t t_col = column_of("t_s");
  const size_t goal_col = column_of("goal_id");
  std::vector<std::array<size_t, kFieldCount>> joint_cols;
  for (int j : log.joints) {
    std::array<size_t, kFieldCount> cols{};
    for (int f = 0; f < kFieldCount; ++f) {
      cols[f] = column_of(std::string(kFieldNames[f]) + "_" + std::to_string(j));
    }
    joint_cols.push_back(cols);
    log.columns.push_back({j, {}});
  }

  // The samples.
  std::vector<double> values(names.size());
  while (std::getline(in, line)) {
    ++line_no;
    const bool complete = !in.eof();  // a last line without '\n' may be cut short
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const auto fields = split_csv(line);
    if (fields.size() != names.size()) {
      if (!complete && fields.size() < names.size()) {
        std::cerr << "armstack plot: " << where(path, line_no) << ": the last line is cut short ("
                  << fields.size() << " of " << names.size() << " fields); ignored\n";
        break;
      }
      throw PlotError(where(path, line_no) + ": " + std::to_string(fields.size()) +
                      " fields, but the column header (line " + std::to_string(header_no) +
                      ") has " + std::to_string(names.size()) +
                      "; every line needs one value per column (a truncated or mixed file?)");
    }
    const auto bad_number = [&](size_t i, const char* kind) {
      return PlotError(where(path, line_no) + ":" + std::to_string(fields[i].column) + ": '" +
                       trim(fields[i].text).substr(0, 40) + "' in column " + trim(names[i].text) +
                       " is not " + kind + "; fix or remove the line");
    };
    int64_t goal = 0;
    if (!parse_number(fields[goal_col].text, goal))
      throw bad_number(goal_col, "an integer goal id");
    for (size_t i = 0; i < fields.size(); ++i) {
      if (i == goal_col) continue;
      if (!parse_number(fields[i].text, values[i])) throw bad_number(i, "a number");
    }
    const double t = values[t_col];
    if (!std::isfinite(t)) throw bad_number(t_col, "a finite time");
    if (!log.t.empty() && t < log.t.back()) {
      throw PlotError(where(path, line_no) + ": t_s " + trim(fields[t_col].text) +
                      " is before the previous sample's; the log must be in time order");
    }
    log.t.push_back(t);
    log.goal.push_back(goal);
    for (size_t k = 0; k < joint_cols.size(); ++k) {
      for (int f = 0; f < kFieldCount; ++f) log.columns[k].f[f].push_back(values[joint_cols[k][f]]);
    }
  }
  if (log.t.empty()) throw PlotError(path + ": no samples after the column header");
  return log;
}

// The merged run: one time base, every logged joint (by index).
struct Recording {
  std::vector<std::string> files;
  std::string robot;  // as given (log header or --robot)
  double rate_hz = 0.0;
  std::vector<double> t;
  std::vector<int64_t> goal;
  std::map<int, JointColumns> joints;
};

Recording merge(std::vector<LogFile> logs) {
  Recording run;
  size_t base = 0;
  for (size_t i = 1; i < logs.size(); ++i) {
    if (logs[i].t.size() > logs[base].t.size()) base = i;
  }
  for (const auto& log : logs) {
    run.files.push_back(log.path);
    if (log.robot != logs[0].robot) {
      throw PlotError(where(log.path, size_t(log.robot_line)) + ": robot '" + log.robot +
                      "', but " + where(logs[0].path, size_t(logs[0].robot_line)) + " says '" +
                      logs[0].robot + "'; give the logs of one robot (or --robot)");
    }
  }
  LogFile& b = logs[base];
  run.robot = b.robot;
  run.rate_hz = b.rate_hz;
  run.t = b.t;
  run.goal = b.goal;
  std::map<int, std::string> owner;
  for (const auto& log : logs) {
    for (int j : log.joints) {
      const auto [it, fresh] = owner.emplace(j, log.path);
      if (!fresh) {
        throw PlotError(where(log.path, size_t(log.joints_line)) + ": joint " + std::to_string(j) +
                        " is also in " + it->second + "; give each joint's log once");
      }
    }
  }
  for (auto& c : b.columns) run.joints[c.joint] = std::move(c);
  for (size_t li = 0; li < logs.size(); ++li) {
    if (li == base) continue;
    const LogFile& log = logs[li];
    // Nearest sample within half a period (of the slower log).
    const double tolerance = 0.5 / std::min(b.rate_hz, log.rate_hz);
    std::vector<long> match(run.t.size(), -1);
    size_t k = 0, matched = 0;
    for (size_t i = 0; i < run.t.size(); ++i) {
      while (k + 1 < log.t.size() &&
             std::abs(log.t[k + 1] - run.t[i]) <= std::abs(log.t[k] - run.t[i])) {
        ++k;
      }
      if (std::abs(log.t[k] - run.t[i]) <= tolerance) {
        match[i] = long(k);
        ++matched;
      }
    }
    if (matched == 0) {
      throw PlotError(log.path + ": no sample lies within half a period (" +
                      std::to_string(tolerance * 1e3) + " ms) of one in " + b.path + " (t_s " +
                      std::to_string(log.t.front()) + " .. " + std::to_string(log.t.back()) +
                      " s against " + std::to_string(run.t.front()) + " .. " +
                      std::to_string(run.t.back()) + " s); give logs of the same run");
    }
    if (matched < run.t.size() * 9 / 10) {
      std::cerr << "armstack plot: only " << matched << " of " << run.t.size() << " samples of "
                << b.path << " have a sample of " << log.path
                << " within half a period; its joints have gaps\n";
    }
    for (const auto& c : log.columns) {
      JointColumns merged{c.joint, {}};
      for (int f = 0; f < kFieldCount; ++f) {
        auto& out = merged.f[f];
        out.resize(run.t.size());
        for (size_t i = 0; i < run.t.size(); ++i) {
          out[i] = match[i] >= 0 ? c.f[f][size_t(match[i])] : kNaN;
        }
      }
      run.joints[c.joint] = std::move(merged);
    }
  }
  return run;
}

// Keeps only the samples in [from, to].
void crop(Recording& run, std::optional<double> from, std::optional<double> to) {
  if (!from && !to) return;
  const double lo = from.value_or(-std::numeric_limits<double>::infinity());
  const double hi = to.value_or(std::numeric_limits<double>::infinity());
  const auto b = size_t(std::lower_bound(run.t.begin(), run.t.end(), lo) - run.t.begin());
  const auto e = size_t(std::upper_bound(run.t.begin(), run.t.end(), hi) - run.t.begin());
  if (b >= e) {
    throw PlotError("no samples between --from and --to: the log covers " +
                    std::to_string(run.t.front()) + " .. " + std::to_string(run.t.back()) +
                    " s since its first tick");
  }
  auto cut = [&](auto& v) { v = std::vector(v.begin() + long(b), v.begin() + long(e)); };
  cut(run.t);
  cut(run.goal);
  for (auto& [j, c] : run.joints) {
    for (auto& f : c.f) cut(f);
  }
}

struct Goal {
  int64_t id = 0;
  size_t begin = 0, end = 0;  // sample range
};

std::vector<Goal> goals_of(const Recording& run) {
  std::vector<Goal> goals;
  for (size_t i = 0; i < run.goal.size(); ++i) {
    const bool starts = run.goal[i] != 0 && (i == 0 || run.goal[i] != run.goal[i - 1]);
    if (!goals.empty() && goals.back().end == 0 && (i > 0 && run.goal[i] != run.goal[i - 1])) {
      goals.back().end = i;
    }
    if (starts) goals.push_back({run.goal[i], i, 0});
  }
  if (!goals.empty() && goals.back().end == 0) goals.back().end = run.goal.size();
  return goals;
}

// The end-effector view of the run (every joint logged).
struct Cartesian {
  std::array<std::vector<double>, 3> p_ref, p;  // m
  std::vector<double> speed_ref, speed, accel_ref, accel, error_mm;
  int smoothing_samples = 1;
};

double norm3(double x, double y, double z) {
  return std::sqrt(x * x + y * y + z * z);
}

Cartesian cartesian(const Recording& run, const model::RobotKinematics& kin, double smooth_s) {
  const size_t n = run.t.size(), dof = size_t(kin.dof());
  Cartesian c;
  std::array<std::vector<double>, 3> v;
  for (int k = 0; k < 3; ++k) {
    c.p_ref[k].assign(n, kNaN);
    c.p[k].assign(n, kNaN);
    v[k].assign(n, kNaN);
  }
  c.speed_ref.assign(n, kNaN);
  c.speed.assign(n, kNaN);
  c.accel_ref.assign(n, kNaN);
  c.error_mm.assign(n, kNaN);
  Eigen::VectorXd q_ref(dof), qd_ref(dof), qdd_ref(dof), q(dof), qd(dof);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(Eigen::Index(dof));
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < dof; ++j) {
      const auto& f = run.joints.at(int(j)).f;
      const auto e = Eigen::Index(j);
      q_ref[e] = f[kQRef][i];
      qd_ref[e] = f[kQdRef][i];
      qdd_ref[e] = f[kQddRef][i];
      q[e] = f[kQ][i];
      qd[e] = f[kQd][i];
    }
    if (q_ref.allFinite() && qd_ref.allFinite() && qdd_ref.allFinite()) {
      if (auto r = kin.forward_state(q_ref, qd_ref, qdd_ref)) {
        for (int k = 0; k < 3; ++k) c.p_ref[k][i] = r->position[k];
        c.speed_ref[i] = r->velocity.norm();
        c.accel_ref[i] = r->acceleration.norm();
      }
    }
    if (q.allFinite() && qd.allFinite()) {
      if (auto m = kin.forward_state(q, qd, zero)) {
        for (int k = 0; k < 3; ++k) {
          c.p[k][i] = m->position[k];
          v[k][i] = m->velocity[k];
        }
        c.speed[i] = m->velocity.norm();
      }
    }
    c.error_mm[i] = 1e3 * norm3(c.p_ref[0][i] - c.p[0][i], c.p_ref[1][i] - c.p[1][i],
                                c.p_ref[2][i] - c.p[2][i]);
  }
  // Measured acceleration: central differences of the measured velocity,
  // each component smoothed by a centred moving average (NaNs skipped).
  const long half = std::max(0L, long(std::lround(0.5 * smooth_s * run.rate_hz)));
  c.smoothing_samples = int(2 * half + 1);
  std::array<std::vector<double>, 3> a;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> raw(n, kNaN);
    for (size_t i = 1; i + 1 < n; ++i) {
      const double dt = run.t[i + 1] - run.t[i - 1];
      if (dt > 0.0) raw[i] = (v[k][i + 1] - v[k][i - 1]) / dt;
    }
    a[k].assign(n, kNaN);
    double sum = 0.0;
    long count = 0;
    auto add = [&](long i, int sign) {  // the window is [i - half, i + half]
      if (i >= 0 && i < long(n) && std::isfinite(raw[size_t(i)])) {
        sum += sign * raw[size_t(i)];
        count += sign;
      }
    };
    for (long i = 0; i <= half; ++i) add(i, +1);
    for (long i = 0; i < long(n); ++i) {
      if (std::isfinite(raw[size_t(i)]) && count > 0) a[k][size_t(i)] = sum / double(count);
      add(i - half, -1);
      add(i + half + 1, +1);
    }
  }
  c.accel.assign(n, kNaN);
  for (size_t i = 0; i < n; ++i) c.accel[i] = norm3(a[0][i], a[1][i], a[2][i]);
  return c;
}

struct Stats {
  double rms = kNaN, max = kNaN, t_max = kNaN;
  size_t count = 0;
};

Stats stats(const std::vector<double>& v, const std::vector<double>& t, size_t b, size_t e) {
  Stats s;
  double sum = 0.0;
  for (size_t i = b; i < e; ++i) {
    if (!std::isfinite(v[i])) continue;
    const double a = std::abs(v[i]);
    sum += a * a;
    if (s.count == 0 || a > s.max) {
      s.max = a;
      s.t_max = t[i];
    }
    ++s.count;
  }
  if (s.count > 0) s.rms = std::sqrt(sum / double(s.count));
  return s;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

std::string exact(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// Intervals where sat == 1.
std::vector<plot::Interval> saturated(const std::vector<double>& sat, const std::vector<double>& t,
                                      double half_period) {
  std::vector<plot::Interval> out;
  for (size_t i = 0; i < sat.size(); ++i) {
    if (!(sat[i] > 0.5)) continue;
    const double x0 = t[i] - half_period, x1 = t[i] + half_period;
    if (!out.empty() && x0 <= out.back().x1 + 1e-12) {
      out.back().x1 = x1;
    } else {
      out.push_back({x0, x1});
    }
  }
  return out;
}

struct Options {
  std::vector<std::string> logs;
  std::string output;
  std::string robot;
  std::optional<double> from, to;
  double width = 960;
  double smooth_ms = 10;
};

struct Output {
  std::string file, title, caption;
};

class PlotJob {
 public:
  explicit PlotJob(const Options& o) : o_(o) {}

  int run() {
    std::vector<LogFile> logs;
    for (const auto& path : o_.logs) logs.push_back(read_log(path));
    // Where the robot and each joint were named (for messages; `logs` is moved).
    const std::string robot_origin = where(logs.front().path, size_t(logs.front().robot_line));
    std::map<int, std::string> joint_origin;
    for (const auto& log : logs) {
      for (int j : log.joints) joint_origin.emplace(j, where(log.path, size_t(log.joints_line)));
    }
    const std::string robot_arg = o_.robot.empty() ? logs.front().robot : o_.robot;
    if (!o_.robot.empty()) {
      for (auto& log : logs) log.robot = o_.robot;
    }
    run_ = merge(std::move(logs));
    // The axis is time since the log's first tick: t_s is the controller's
    // monotonic clock, whose zero is the machine's boot.
    log_start_t_s_ = run_.t.front();
    for (double& t : run_.t) t -= log_start_t_s_;
    crop(run_, o_.from, o_.to);
    try {
      robot_ = config::load_robot(config::find_robot(robot_arg));
    } catch (const config::ConfigError& e) {
      const std::string origin =
          o_.robot.empty() ? robot_origin + ": robot '" + robot_arg + "' (from '# robot:')"
                           : "--robot '" + robot_arg + "'";
      throw PlotError(origin + " cannot be loaded: " + e.what() + "; or give --robot NAME|PATH");
    }
    for (const auto& [j, c] : run_.joints) {
      if (size_t(j) >= robot_.joint_count()) {
        throw PlotError(joint_origin[j] + ": joint " + std::to_string(j) +
                        " is not a joint of robot " + robot_.name() + ", which has " +
                        std::to_string(robot_.joint_count()) + " (0.." +
                        std::to_string(robot_.joint_count() - 1) +
                        "); check '# joints:' or give the right --robot");
      }
    }
    kin_ = model::make_kinematics(robot_);
    all_joints_ = run_.joints.size() == size_t(kin_->dof());
    goals_ = goals_of(run_);
    figures_common();
    if (all_joints_) {
      cart_ = cartesian(run_, *kin_, o_.smooth_ms * 1e-3);
    } else {
      std::string logged;
      for (const auto& [j, c] : run_.joints)
        logged += (logged.empty() ? "" : ", ") + std::to_string(j);
      note_ = "The end-effector figures and the Cartesian error need every joint of " +
              robot_.name() + " (0.." + std::to_string(kin_->dof() - 1) + "); the logs have joint" +
              (run_.joints.size() > 1 ? "s " : " ") + logged +
              ", so they are skipped. Give every joint's log to see them.";
      std::cerr << "armstack plot: " << note_ << "\n";
    }

    std::error_code ec;
    fs::create_directories(o_.output, ec);
    if (ec)
      throw PlotError(o_.output + ": cannot create the output directory (" + ec.message() + ")");

    if (all_joints_) {
      end_effector_position();
      end_effector_speed();
      end_effector_acceleration();
    }
    joint_figure(kQRef, kQ, "joint_angles.svg", "Joint angles", "q", "rad",
                 "Reference q_ref (dashed) and measured q (solid) per joint.");
    joint_figure(kQdRef, kQd, "joint_rates.svg", "Joint rates", "q\u0307", "rad/s",
                 "Reference qd_ref (dashed) and measured qd (solid) per joint.");
    torques();
    control_signals();
    tracking_error();
    write_index();

    std::cout << "wrote " << outputs_.size() << " figures and index.html to " << o_.output << "\n";
    for (const auto& line : summary_lines_) std::cout << "  " << line << "\n";
    return kOk;
  }

 private:
  // What every figure shares: time axis, goal spans and start markers.
  void figures_common() {
    summary_lines_.push_back("time axis: 0 s is the first logged tick (t_s " +
                             fixed(log_start_t_s_, 3) + " s)");
    for (size_t g = 0; g < goals_.size(); ++g) {
      const auto& goal = goals_[g];
      const double t0 = run_.t[goal.begin];
      const double t1 = goal.end < run_.t.size() ? run_.t[goal.end] : run_.t.back();
      events_.push_back({t0, "goal " + std::to_string(g + 1),
                         "goal " + std::to_string(g + 1) + ": id " + std::to_string(goal.id) +
                             ", starts at " + fixed(t0, 3) + " s"});
      spans_.push_back({t0, t1});
    }
  }

  plot::Figure figure(const std::string& title, const std::string& caption) const {
    plot::Figure f;
    f.title = title;
    f.caption = caption;
    if (!goals_.empty()) {
      f.caption +=
          " Shaded: a goal is active; dashed vertical lines: goal starts (goal_id changes).";
    }
    f.x_label = "time since the first logged tick (s)";
    f.events = events_;
    f.spans = spans_;
    f.span_label = "goal active";
    f.x_min = run_.t.front();
    f.x_max = run_.t.back() > run_.t.front() ? run_.t.back() : run_.t.front() + 1.0;
    f.width = o_.width;
    return f;
  }

  std::string joint_title(int j) const {
    return "joint " + std::to_string(j) + " \u00b7 " + robot_.proto.joints(j).name();
  }

  void save(const std::string& file, const plot::Figure& f) {
    const std::string svg = plot::render_svg(f);
    if (auto e = plot::xml_error(svg)) {
      throw std::logic_error("internal error: " + file + " is not well-formed XML: " + *e);
    }
    const fs::path path = fs::path(o_.output) / file;
    std::ofstream out(path, std::ios::binary);
    out << svg;
    out.close();
    if (!out) throw PlotError(path.string() + ": cannot write (" + std::strerror(errno) + ")");
    outputs_.push_back({file, f.title, f.caption});
  }

  static plot::Series measured(const std::string& label, const std::vector<double>& t,
                               std::vector<double> y, const std::string& colour) {
    return {label, t, std::move(y), {colour, plot::Dash::solid, 2.0}};
  }
  static plot::Series reference(const std::string& label, const std::vector<double>& t,
                                std::vector<double> y) {
    return {label, t, std::move(y), {plot::kReferenceColor, plot::Dash::dashed, 1.3}};
  }

  void end_effector_position() {
    plot::Figure f = figure(
        "End-effector position",
        "Reference (dashed): forward kinematics of q_ref; measured (solid): forward kinematics of "
        "the measured joint positions q. Robot " +
            robot_.name() +
            (robot_.kind == config::RobotKind::five_bar ? " (planar: x and y only)." : "."));
    const char* axes[] = {"x", "y", "z"};
    const int count = robot_.kind == config::RobotKind::five_bar ? 2 : 3;
    for (int k = 0; k < count; ++k) {
      plot::Panel p;
      p.title = std::string(axes[k]);
      p.y_label = std::string(axes[k]) + " (m)";
      p.series.push_back(measured("measured", run_.t, cart_.p[k], plot::palette(size_t(k))));
      p.series.push_back(reference("reference", run_.t, cart_.p_ref[k]));
      f.panels.push_back(std::move(p));
    }
    save("ee_position.svg", f);
  }

  void end_effector_speed() {
    plot::Figure f = figure("End-effector speed",
                            "|v| of the end effector. Reference (dashed): J(q_ref) qd_ref; "
                            "measured (solid): J(q) qd from the measured joint state.");
    plot::Panel p;
    p.title = "|v|";
    p.y_label = "|v| (m/s)";
    p.y_min = 0.0;
    p.height = 240;
    p.series.push_back(measured("measured", run_.t, cart_.speed, plot::palette(0)));
    p.series.push_back(reference("reference", run_.t, cart_.speed_ref));
    f.panels.push_back(std::move(p));
    save("ee_speed.svg", f);
  }

  void end_effector_acceleration() {
    const auto half_window = cart_.smoothing_samples / 2;  // samples each side of the centre
    const double half_window_ms = double(half_window) / run_.rate_hz * 1e3;
    plot::Figure f = figure(
        "End-effector acceleration",
        "|a| of the end effector. Reference (dashed): J(q_ref) qdd_ref + J\u0307 qd_ref. Measured "
        "(solid): central differences of the measured end-effector velocity J(q) qd, smoothed "
        "lightly by a centred moving average over " +
            std::to_string(cart_.smoothing_samples) + " samples (\u00b1" +
            fixed(half_window_ms, 1) + " ms); the log has no measured acceleration.");
    plot::Panel p;
    p.title = "|a|";
    p.y_label = "|a| (m/s\u00b2)";
    p.y_min = 0.0;
    p.height = 240;
    p.series.push_back(
        measured("measured (differenced, smoothed)", run_.t, cart_.accel, plot::palette(1)));
    p.series.push_back(reference("reference", run_.t, cart_.accel_ref));
    f.panels.push_back(std::move(p));
    save("ee_acceleration.svg", f);
  }

  void joint_figure(Field ref, Field meas, const std::string& file, const std::string& title,
                    const std::string& symbol, const std::string& unit,
                    const std::string& caption) {
    plot::Figure f = figure(title, caption);
    for (const auto& [j, c] : run_.joints) {
      plot::Panel p;
      p.title = joint_title(j);
      p.y_label = symbol + " (" + unit + ")";
      p.height = 150;
      p.series.push_back(measured("measured", run_.t, c.f[meas], plot::palette(size_t(j))));
      p.series.push_back(reference("reference", run_.t, c.f[ref]));
      f.panels.push_back(std::move(p));
    }
    save(file, f);
  }

  // The controller's output limit, shown inside the plot when u comes near it.
  std::vector<plot::HLine> limit_lines(const JointColumns& c) const {
    const double limit = robot_.proto.joints(c.joint).gains().output_limit_nm();
    if (!(limit > 0.0)) return {};
    const bool near = stats(c.f[kU], run_.t, 0, run_.t.size()).max >= 0.7 * limit;
    const plot::Style s{"#A0302A", plot::Dash::dotted, 1.4};
    const std::string label = "output limit \u00b1" + fixed(limit, 1) + " N m";
    return {{limit, label, s, near}, {-limit, label, s, near}};
  }

  plot::Bands saturation_bands(const JointColumns& c) const {
    return {"saturated", "#D55E00", 0.22, saturated(c.f[kSat], run_.t, 0.5 / run_.rate_hz)};
  }

  void torques() {
    plot::Figure f =
        figure("Motor torques",
               "Commanded motor torque u (dashed; after saturation) and the torque the "
               "driver reports as applied, tau (solid), per joint. Red-orange shading: the "
               "controller output saturated.");
    for (const auto& [j, c] : run_.joints) {
      plot::Panel p;
      p.title = joint_title(j);
      p.y_label = "torque (N m)";
      p.height = 150;
      p.series.push_back(measured("applied tau", run_.t, c.f[kTau], plot::palette(size_t(j))));
      p.series.push_back(
          {"commanded u", run_.t, c.f[kU], {plot::kReferenceColor, plot::Dash::dashed, 1.3}});
      p.bands.push_back(saturation_bands(c));
      p.hlines = limit_lines(c);
      f.panels.push_back(std::move(p));
    }
    save("motor_torques.svg", f);
  }

  void control_signals() {
    plot::Figure f =
        figure("Control signals",
               "Controller output per joint: feed-forward ff, feedback fb (PID) and "
               "their total u = ff + fb after saturation. Red-orange shading: the output "
               "saturated (sat = 1).");
    for (const auto& [j, c] : run_.joints) {
      plot::Panel p;
      p.title = joint_title(j);
      p.y_label = "torque (N m)";
      p.height = 160;
      p.series.push_back(
          {"feed-forward ff", run_.t, c.f[kFf], {plot::palette(2), plot::Dash::dash_dot, 1.4}});
      p.series.push_back(
          {"feedback fb", run_.t, c.f[kFb], {plot::palette(4), plot::Dash::solid, 1.4}});
      p.series.push_back({"total u", run_.t, c.f[kU], {plot::palette(0), plot::Dash::solid, 1.8}});
      p.bands.push_back(saturation_bands(c));
      p.hlines = limit_lines(c);
      f.panels.push_back(std::move(p));
    }
    save("control_signals.svg", f);
  }

  void tracking_error() {
    plot::Figure f = figure(
        "Tracking error",
        all_joints_
            ? "Cartesian error |p_ref \u2212 p| of the end effector (forward kinematics of "
              "q_ref and q) in mm, and joint errors q_ref \u2212 q in mrad."
            : "Joint errors q_ref \u2212 q in mrad (the Cartesian error needs every joint).");
    if (all_joints_) {
      plot::Panel p;
      p.title = "Cartesian error";
      p.y_label = "|e| (mm)";
      p.y_min = 0.0;
      p.series.push_back(measured("|p_ref \u2212 p|", run_.t, cart_.error_mm, plot::palette(0)));
      f.panels.push_back(std::move(p));
    }
    plot::Panel p;
    p.title = "Joint errors";
    p.y_label = "q_ref \u2212 q (mrad)";
    for (const auto& [j, c] : run_.joints) {
      std::vector<double> e(run_.t.size());
      for (size_t i = 0; i < e.size(); ++i) e[i] = 1e3 * (c.f[kQRef][i] - c.f[kQ][i]);
      p.series.push_back(measured(joint_title(j), run_.t, std::move(e), plot::palette(size_t(j))));
    }
    f.panels.push_back(std::move(p));
    save("tracking_error.svg", f);
  }

  void write_index() {
    using plot::xml_escape;
    const auto n = run_.t.size();
    const double duration = run_.t.back() - run_.t.front();
    std::vector<std::vector<double>> joint_err;
    for (const auto& [j, c] : run_.joints) {
      std::vector<double> e(n);
      for (size_t i = 0; i < n; ++i) e[i] = 1e3 * (c.f[kQRef][i] - c.f[kQ][i]);
      joint_err.push_back(std::move(e));
    }
    Stats worst_joint;
    int worst_j = -1;
    {
      size_t k = 0;
      for (const auto& [j, c] : run_.joints) {
        const Stats s = stats(joint_err[k++], run_.t, 0, n);
        if (s.count > 0 && (worst_j < 0 || s.max > worst_joint.max)) {
          worst_joint = s;
          worst_j = j;
        }
      }
    }
    const Stats cart = all_joints_ ? stats(cart_.error_mm, run_.t, 0, n) : Stats{};

    std::string files;
    for (const auto& file : run_.files) files += (files.empty() ? "" : ", ") + file;
    std::string h;
    h += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n";
    h += "<title>" + xml_escape("armstack plot: " + robot_.name()) + "</title>\n";
    h += R"(<style>
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 24px auto; max-width: 1000px; color: #222; }
h1 { font-size: 22px; margin-bottom: 4px; } h2 { font-size: 17px; margin: 28px 0 6px; }
p.sub { color: #555; margin-top: 0; } p.note { background: #fff4e0; border-left: 4px solid #E69F00; padding: 6px 10px; }
table { border-collapse: collapse; margin: 8px 0 16px; font-size: 14px; }
th, td { border-bottom: 1px solid #ddd; padding: 4px 12px; text-align: left; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
th { background: #f3f5f8; } figure { margin: 0 0 12px; } figure img { max-width: 100%; border: 1px solid #e3e3e3; }
figcaption { color: #555; font-size: 13px; margin-top: 4px; } nav a { margin-right: 14px; }
</style>
</head>
<body>
)";
    h += "<h1>" + xml_escape("Run of " + robot_.name()) + "</h1>\n";
    h += "<p class=\"sub\">" + xml_escape(files) + " \u2014 " + std::to_string(n) + " samples at " +
         fixed(run_.rate_hz, 0) + " Hz, joints " + xml_escape(joint_list()) + "</p>\n";
    if (!note_.empty()) h += "<p class=\"note\">" + xml_escape(note_) + "</p>\n";

    auto row = [&](const std::string& name, const std::string& id, double value,
                   const std::string& shown) {
      h += "<tr><th>" + xml_escape(name) + "</th><td class=\"num\" id=\"" + id +
           "\" data-value=\"" + exact(value) + "\">" + xml_escape(shown) + "</td></tr>\n";
    };
    h += "<h2>Summary</h2>\n<table id=\"summary\">\n";
    row("duration", "duration_s", duration, fixed(duration, 3) + " s");
    if (all_joints_) {
      row("RMS Cartesian error", "rms_cartesian_error_mm", cart.rms, fixed(cart.rms, 4) + " mm");
      row("max Cartesian error", "max_cartesian_error_mm", cart.max,
          fixed(cart.max, 4) + " mm at " + fixed(cart.t_max, 3) + " s");
    }
    row("max joint error", "max_joint_error_mrad", worst_joint.max,
        fixed(worst_joint.max, 4) + " mrad" +
            (worst_j >= 0 ? " (joint " + std::to_string(worst_j) + " at " +
                                fixed(worst_joint.t_max, 3) + " s)"
                          : std::string()));
    row("goals", "goal_count", double(goals_.size()), std::to_string(goals_.size()));
    h += "</table>\n";
    summary_lines_.push_back("duration " + fixed(duration, 3) + " s, " +
                             std::to_string(goals_.size()) + " goal(s)");
    if (all_joints_) {
      summary_lines_.push_back("Cartesian error: RMS " + fixed(cart.rms, 4) + " mm, max " +
                               fixed(cart.max, 4) + " mm");
    }
    summary_lines_.push_back("max joint error " + fixed(worst_joint.max, 4) + " mrad");

    h += "<h2>Joints</h2>\n<table id=\"joints\">\n<tr><th>joint</th><th>RMS error</th><th>max "
         "error</th><th>max |u|</th><th>saturated</th></tr>\n";
    {
      size_t k = 0;
      for (const auto& [j, c] : run_.joints) {
        const Stats s = stats(joint_err[k++], run_.t, 0, n);
        const Stats u = stats(c.f[kU], run_.t, 0, n);
        size_t sat = 0, known = 0;
        for (double v : c.f[kSat]) {
          if (!std::isfinite(v)) continue;
          ++known;
          sat += v > 0.5;
        }
        h += "<tr><td>" + xml_escape(joint_title(j)) + "</td><td class=\"num\">" + fixed(s.rms, 4) +
             " mrad</td><td class=\"num\">" + fixed(s.max, 4) + " mrad</td><td class=\"num\">" +
             fixed(u.max, 3) + " N m</td><td class=\"num\">" +
             fixed(known ? 100.0 * double(sat) / double(known) : kNaN, 2) + " %</td></tr>\n";
      }
    }
    h += "</table>\n";

    if (!goals_.empty()) {
      constexpr size_t kMaxRows = 200;
      h += "<h2>Goals</h2>\n<table id=\"goals\">\n<tr><th>#</th><th>goal id</th><th>start</th>"
           "<th>duration</th>";
      if (all_joints_) h += "<th>RMS Cartesian error</th><th>max Cartesian error</th>";
      h += "</tr>\n";
      for (size_t g = 0; g < goals_.size() && g < kMaxRows; ++g) {
        const auto& goal = goals_[g];
        const double t0 = run_.t[goal.begin];
        const double t1 = goal.end < n ? run_.t[goal.end] : run_.t.back();
        h += "<tr><td>" + std::to_string(g + 1) + "</td><td>" + std::to_string(goal.id) +
             "</td><td class=\"num\">" + fixed(t0, 3) + " s</td><td class=\"num\">" +
             fixed(t1 - t0, 3) + " s</td>";
        if (all_joints_) {
          const Stats s = stats(cart_.error_mm, run_.t, goal.begin, goal.end);
          h += "<td class=\"num\">" + fixed(s.rms, 4) + " mm</td><td class=\"num\">" +
               fixed(s.max, 4) + " mm</td>";
        }
        h += "</tr>\n";
      }
      h += "</table>\n";
      if (goals_.size() > kMaxRows) {
        h += "<p>" + std::to_string(goals_.size() - kMaxRows) + " more goals not listed.</p>\n";
      }
    }

    h += "<h2>Figures</h2>\n<nav>";
    for (const auto& out : outputs_) {
      h += "<a href=\"#" + xml_escape(out.file) + "\">" + xml_escape(out.title) + "</a>";
    }
    h += "</nav>\n";
    for (const auto& out : outputs_) {
      h += "<section id=\"" + xml_escape(out.file) + "\">\n<h2>" + xml_escape(out.title) +
           "</h2>\n<figure><img src=\"" + xml_escape(out.file) + "\" alt=\"" +
           xml_escape(out.title) + "\"/><figcaption>" + xml_escape(out.caption) +
           "</figcaption></figure>\n</section>\n";
    }
    h += "</body>\n</html>\n";
    if (auto e = plot::xml_error(h)) {
      throw std::logic_error("internal error: index.html is not well-formed: " + *e);
    }
    const fs::path path = fs::path(o_.output) / "index.html";
    std::ofstream out(path, std::ios::binary);
    out << h;
    out.close();
    if (!out) throw PlotError(path.string() + ": cannot write (" + std::strerror(errno) + ")");
  }

  std::string joint_list() const {
    std::string s;
    for (const auto& [j, c] : run_.joints) s += (s.empty() ? "" : ", ") + std::to_string(j);
    return s;
  }

  const Options& o_;
  Recording run_;
  double log_start_t_s_ = 0;  // t_s of the first tick, the axis's zero
  config::RobotConfig robot_;
  std::unique_ptr<model::RobotKinematics> kin_;
  bool all_joints_ = false;
  std::vector<Goal> goals_;
  Cartesian cart_;
  std::vector<plot::Event> events_;
  std::vector<plot::Interval> spans_;
  std::vector<Output> outputs_;
  std::vector<std::string> summary_lines_;
  std::string note_;
};

}  // namespace

Run add_plot_command(CLI::App& app) {
  auto o = std::make_shared<Options>();
  app.add_option("LOG", o->logs,
                 "control log(s), CSV 'armstack control log v1'; one per joint process are merged "
                 "on t_s")
      ->required();
  app.add_option("-o,--output", o->output, "directory for the SVG figures and index.html")
      ->required();
  app.add_option("--robot", o->robot,
                 "robot name or config (.pbtxt) (default: the log's '# robot:')");
  app.add_option("--from", o->from,
                 "first instant to plot, s since the log's first tick (default: 0)");
  app.add_option("--to", o->to,
                 "last instant to plot, s since the log's first tick (default: its end)");
  app.add_option("--width", o->width, "figure width in px (default 960)")
      ->check(CLI::Range(480.0, 4000.0));
  app.add_option("--smooth-ms", o->smooth_ms,
                 "moving-average window for the measured acceleration, ms (default 10)")
      ->check(CLI::Range(0.0, 1000.0));
  return [o] {
    try {
      return PlotJob(*o).run();
    } catch (const PlotError& e) {
      std::cerr << "armstack plot: " << e.what() << "\n";
      return int(kFailure);
    }
  };
}

}  // namespace armstack::cli
