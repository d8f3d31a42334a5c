// armstack accuracy: an ISO 9283-style positioning test. Starts a deployment
// on a private domain (under the supervisor, libs/launch), visits a pose set's
// poses in order for N cycles as goals, measures each attained position from
// averaged joint states, and reports pose accuracy AP and repeatability RP.

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "armstack/config/deployment.hpp"
#include "armstack/config/program.hpp"
#include "armstack/launch/supervisor.hpp"
#include "armstack/model/iso9283.hpp"
#include "armstack/model/robot_kinematics.hpp"
#include "armstack/runtime/domain_claim.hpp"
#include "armstack/runtime/health.hpp"
#include "armstack/runtime/stop.hpp"
#include "armstack/runtime/topics.hpp"
#include "armstack/services/goal_status.hpp"
#include "armstack/services/joint_state_cache.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace armstack::cli {

namespace {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace topics = runtime::topics;

struct AccuracyOptions {
  std::string deployment;
  std::string poses;
  int cycles = 0;
  std::string out = ".";
  std::optional<uint32_t> domain;
  std::string robot;  // which robot of a multi-robot deployment
  double settle = 0.2;
  int samples = 50;
  double ready_timeout = 60;
};

// A deployment file, or a name in deploy/ (here, or beside the robot configs).
fs::path resolve_deployment(const std::string& d) {
  if (fs::exists(d)) return d;
  if (d.find('/') == std::string::npos) {
    const std::string file = d.ends_with(".pbtxt") ? d : d + ".pbtxt";
    std::vector<fs::path> candidates = {fs::path("deploy") / file};
    try {
      candidates.push_back(config::find_robot("arm3r").parent_path().parent_path() / file);
    } catch (const config::ConfigError&) {
    }
    for (const auto& c : candidates) {
      if (fs::exists(c)) return c;
    }
  }
  throw CLI::ValidationError("--deployment: no deployment file or name '" + d + "'");
}

// The deployment under the supervisor (libs/launch) on its own thread; its
// output goes to a log file, its last lines kept for an error message.
class DeploymentRun {
 public:
  DeploymentRun(const config::LoadedDeployment& deployment, uint32_t domain, const fs::path& log)
      : log_(log) {
    launch::SupervisorOptions o;
    o.domain = domain;
    o.bin_dir = fs::read_symlink("/proc/self/exe").parent_path();
    o.on_line = [this](const std::string& who, const std::string& line) {
      const std::lock_guard lock(mutex_);
      log_ << "[" << who << "] " << line << std::endl;
      last_lines_ += "[" + who + "] " + line + "\n";
      if (last_lines_.size() > 4000) last_lines_.erase(0, last_lines_.size() - 4000);
    };
    supervisor_.emplace(deployment, o);
  }

  bool wait_ready(std::chrono::duration<double> timeout, const runtime::StopSource& stop) {
    const bool ready = supervisor_->wait_ready(timeout, &stop);
    const std::lock_guard lock(mutex_);
    log_ << "[launch] " << (ready ? "all services ready" : "not every service is ready")
         << std::endl;
    return ready;
  }
  // Stops every process; 0 when all stopped cleanly.
  int stop() { return supervisor_->stop(); }
  [[nodiscard]] std::string tail() {
    const std::lock_guard lock(mutex_);
    return last_lines_;
  }

 private:
  std::mutex mutex_;
  std::ofstream log_;
  std::string last_lines_;
  std::optional<launch::BackgroundSupervisor> supervisor_;  // last: stopped first
};

// Where the robot's base is: the first joint axis (3R: the origin, on the
// base yaw axis) or the midpoint of the five-bar's base joints B1, B4.
Eigen::Vector3d base_point(const config::RobotConfig& robot) {
  if (robot.kind == config::RobotKind::five_bar) {
    const auto g = config::five_bar_geometry(robot);
    return Eigen::Vector3d(0.5 * (g.l0 + -g.l0), 0, 0);  // B1 = (+l0, 0), B4 = (-l0, 0)
  }
  return Eigen::Vector3d::Zero();
}

struct Visit {
  int cycle;    // 1-based
  size_t pose;  // index into the pose set
  Eigen::Vector3d attained;
};

std::string fixed(double v, int digits) {
  char s[64];
  std::snprintf(s, sizeof s, "%.*f", digits, v);
  return s;
}

int run_accuracy(const AccuracyOptions& o) {
  // Everything checked before anything starts.
  if (o.cycles < 1)
    throw CLI::ValidationError("--cycles must be at least 1 (got " + std::to_string(o.cycles) +
                               ")");
  if (o.samples < 1) throw CLI::ValidationError("--samples must be at least 1");
  if (!(o.settle >= 0)) throw CLI::ValidationError("--settle must be >= 0 s");
  const fs::path deployment_path = resolve_deployment(o.deployment);
  const config::LoadedDeployment deployment = config::load_deployment(deployment_path);
  std::string robot_name = o.robot;
  if (robot_name.empty()) {
    if (deployment.robots.size() != 1) {
      std::string names;
      for (const auto& [n, r] : deployment.robots) names += (names.empty() ? "" : ", ") + n;
      throw CLI::ValidationError("deployment '" + deployment.proto.name() + "' has robots " +
                                 names + ": give --robot NAME");
    }
    robot_name = deployment.robots.begin()->first;
  }
  const auto robot_it = deployment.robots.find(robot_name);
  if (robot_it == deployment.robots.end())
    throw CLI::ValidationError("deployment '" + deployment.proto.name() + "' has no robot '" +
                               robot_name + "'");
  const config::RobotConfig& robot = robot_it->second;
  const config::LoadedPoseSet set = config::load_pose_set(o.poses, robot);
  const auto kinematics = model::make_kinematics(robot);
  {
    std::string problems;
    const Eigen::VectorXd initial = config::initial_positions(robot);
    for (size_t j = 0; j < set.poses.size(); ++j) {
      model::CartesianState target;
      target.position = set.poses[j].position;
      const auto q = kinematics->inverse(target, initial);
      if (!q) {
        problems += (problems.empty() ? "" : "\n") + set.where[j] + ": pose '" + set.poses[j].name +
                    "' is not reachable by robot '" + robot.name() + "': " + q.error().message;
      }
    }
    if (!problems.empty()) throw config::ConfigError(problems);
  }
  // Private by default, claimed like the tests' domains so no test run or
  // benchmark shares it.
  runtime::DomainClaim claim;
  if (!o.domain) claim = runtime::DomainClaim::first_free(20, 219);
  const uint32_t domain = o.domain.value_or(claim.id().value_or(0));
  fs::create_directories(o.out);

  runtime::StopSource stop;
  runtime::SignalStopper signals(stop);
  const auto& poses = set.poses;
  const double duration = set.proto.move_duration_s();
  std::cout << "accuracy: deployment '" << deployment.proto.name() << "', robot '" << robot.name()
            << "', " << poses.size() << " poses x " << o.cycles << " cycles, domain " << domain
            << std::endl;

  std::vector<Visit> visits;
  std::string failure;
  int failure_code = kOk;
  {
    DeploymentRun launcher(deployment, domain, fs::path(o.out) / "launch.log");
    std::cout << "accuracy: started the deployment's processes" << std::endl;
    dds::Participant participant(dds::DomainOptions{domain, ""});
    dds::Writer<armstack_GoalPose> goals(participant, topics::name(robot.name(), topics::kGoal),
                                         dds::profile("command"));
    dds::Reader<armstack_GoalStatus> statuses(
        participant, topics::name(robot.name(), topics::kGoalStatus), dds::profile("status"));
    runtime::HealthMonitor health(participant, robot.name());
    services::JointStateCache joints(participant, robot.name(), robot.joint_count());

    const auto ready = [&] {
      if (!launcher.wait_ready(std::chrono::duration<double>(o.ready_timeout), stop)) return false;
      const auto deadline = Clock::now() + 15s;
      while (!health.ready("planner") || goals.matched() == 0) {
        if (Clock::now() > deadline || stop.stop_requested()) return false;
        std::this_thread::sleep_for(10ms);
        health.update();
      }
      return true;
    };

    // One move; "" on success, else what went wrong (and the exit code).
    const auto move_to = [&](const Eigen::Vector3d& target) -> std::pair<int, std::string> {
      armstack_GoalPose goal{};
      goal.goal_id = services::new_goal_id();
      goal.position = {target.x(), target.y(), target.z()};
      goal.duration_s = duration;
      goal.mode = armstack_TRAJ_STRETCH;
      goal.motion = set.proto.motion() == config::LIN ? armstack_MOTION_LIN : armstack_MOTION_PTP;
      goal.time_law = set.proto.law() == config::TRAPEZOIDAL ? armstack_LAW_TRAPEZOIDAL
                      : set.proto.law() == config::S_CURVE   ? armstack_LAW_SCURVE
                                                             : armstack_LAW_QUINTIC;
      goals.write(goal);
      const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                               std::chrono::duration<double>(duration + 30.0));
      dds::WaitSet waitset(participant);
      waitset.attach(statuses.condition(), 1);
      std::optional<armstack_GoalStatus> final_status;
      while (!final_status && Clock::now() < deadline && !stop.stop_requested()) {
        waitset.wait(100ms);
        statuses.take_each([&](const armstack_GoalStatus& s, const dds_sample_info_t&) {
          if (s.goal_id != goal.goal_id || final_status) return;
          const bool partial = s.state == armstack_GOAL_SUCCEEDED &&
                               std::string_view(s.stage) != "planner" &&
                               !services::covers_all(s.joint_mask, robot.joint_count());
          if (services::is_terminal(s.state) && !partial) final_status = s;
        });
      }
      if (stop.stop_requested()) return {kFailure, "interrupted"};
      if (!final_status) return {kTimeout, "no final status within the timeout"};
      if (final_status->state == armstack_GOAL_SUCCEEDED) return {kOk, ""};
      std::string what =
          std::string(services::to_string(final_status->state)) + " (" + final_status->stage + ")";
      if (final_status->reason != armstack_REASON_NONE)
        what += " reason " + std::string(services::to_string(final_status->reason));
      if (final_status->text[0] != '\0') what += std::string(": ") + final_status->text;
      return {kAborted, what};
    };

    // The mean of `samples` joint states (a sample: every joint updated),
    // after `settle` s, mapped to the end effector.
    const auto measure = [&]() -> std::optional<Eigen::Vector3d> {
      stop.wait_for(std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(o.settle)));
      joints.update();  // drop what came before the settling time
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot.joint_count()));
      int taken = 0;
      size_t since_last = 0;
      const auto deadline = Clock::now() + 10s;
      while (taken < o.samples && Clock::now() < deadline && !stop.stop_requested()) {
        since_last += joints.update();
        if (since_last >= robot.joint_count() && joints.fresh(50ms)) {
          sum += joints.positions();
          ++taken;
          since_last = 0;
        } else {
          std::this_thread::sleep_for(200us);
        }
      }
      if (taken < o.samples) return std::nullopt;
      const auto x = kinematics->forward(sum / static_cast<double>(taken));
      if (!x) return std::nullopt;
      return *x;
    };

    if (!ready()) {
      failure = "the deployment did not become ready within " + fixed(o.ready_timeout, 0) +
                " s; the launcher said:\n" + launcher.tail();
      failure_code = kTimeout;
    } else {
      std::cout << "accuracy: all services ready" << std::endl;
      // ISO 9283: each pose is approached from the previous one, so cycle 1
      // starts from the last pose too (this move is not measured).
      auto [code, what] = move_to(poses.back().position);
      if (code != kOk) {
        failure =
            "goal for pose " + poses.back().name + " (the approach before cycle 1) failed: " + what;
        failure_code = code;
      }
      for (int cycle = 1; cycle <= o.cycles && failure.empty(); ++cycle) {
        for (size_t j = 0; j < poses.size() && failure.empty(); ++j) {
          std::tie(code, what) = move_to(poses[j].position);
          if (code != kOk) {
            failure = "goal for pose " + poses[j].name + " in cycle " + std::to_string(cycle) +
                      " failed: " + what;
            failure_code = code;
            break;
          }
          const auto attained = measure();
          if (!attained) {
            failure = "no " + std::to_string(o.samples) + " joint-state samples at pose " +
                      poses[j].name + " in cycle " + std::to_string(cycle);
            failure_code = stop.stop_requested() ? kFailure : kTimeout;
            break;
          }
          visits.push_back({cycle, j, *attained});
          std::printf("cycle %d %-4s error %.4f mm\n", cycle, poses[j].name.c_str(),
                      (*attained - poses[j].position).norm() * 1e3);
          std::fflush(stdout);
        }
      }
    }
    const int launch_code = launcher.stop();
    std::cout << "accuracy: stopped the deployment ("
              << (launch_code == 0 ? "cleanly" : "not cleanly") << ")" << std::endl;
  }
  if (!failure.empty()) {
    std::cerr << "armstack accuracy: " << failure << "\n";
    return failure_code;
  }

  // The numbers.
  const Eigen::Vector3d base = base_point(robot);
  {
    std::ofstream csv(fs::path(o.out) / "accuracy.csv");
    csv << "cycle,pose,commanded_x_m,commanded_y_m,commanded_z_m,attained_x_m,attained_y_m,"
           "attained_z_m,error_mm\n";
    char line[400];
    for (const auto& v : visits) {
      const Eigen::Vector3d& c = poses[v.pose].position;
      std::snprintf(line, sizeof line, "%d,%s,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.6f\n", v.cycle,
                    poses[v.pose].name.c_str(), c.x(), c.y(), c.z(), v.attained.x(), v.attained.y(),
                    v.attained.z(), (v.attained - c).norm() * 1e3);
      csv << line;
    }
  }
  nlohmann::json pose_results = nlohmann::json::array();
  std::vector<double> distances, aps;
  std::printf("\n%-6s %8s %8s %8s %8s %8s %10s\n", "pose", "AP mm", "APx mm", "APy mm", "APz mm",
              "RP mm", "dist m");
  for (size_t j = 0; j < poses.size(); ++j) {
    std::vector<Eigen::Vector3d> attained;
    for (const auto& v : visits) {
      if (v.pose == j) attained.push_back(v.attained);
    }
    const auto c = model::iso9283::pose_characteristics(poses[j].position, attained);
    const double distance = (poses[j].position - base).norm();
    distances.push_back(distance);
    aps.push_back(c.ap * 1e3);
    const Eigen::Vector3d& p = poses[j].position;
    pose_results.push_back({{"name", poses[j].name},
                            {"commanded", {p.x(), p.y(), p.z()}},
                            {"barycentre", {c.barycentre.x(), c.barycentre.y(), c.barycentre.z()}},
                            {"AP_mm", c.ap * 1e3},
                            {"APx_mm", c.ap_components.x() * 1e3},
                            {"APy_mm", c.ap_components.y() * 1e3},
                            {"APz_mm", c.ap_components.z() * 1e3},
                            {"l_mean_mm", c.l_mean * 1e3},
                            {"S_l_mm", c.s_l * 1e3},
                            {"RP_mm", c.rp * 1e3},
                            {"distance_from_base_m", distance}});
    std::printf("%-6s %8.4f %8.4f %8.4f %8.4f %8.4f %10.4f\n", poses[j].name.c_str(), c.ap * 1e3,
                c.ap_components.x() * 1e3, c.ap_components.y() * 1e3, c.ap_components.z() * 1e3,
                c.rp * 1e3, distance);
  }
  const auto fit = model::iso9283::linear_fit(distances, aps);
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; };
  const nlohmann::json report = {{"deployment", deployment.proto.name()},
                                 {"robot", robot.name()},
                                 {"cycles", o.cycles},
                                 {"samples", o.samples},
                                 {"settle_s", o.settle},
                                 {"move_duration_s", duration},
                                 {"base", {base.x(), base.y(), base.z()}},
                                 {"poses", pose_results},
                                 {"AP_vs_distance",
                                  {{"slope_mm_per_m", number(fit.slope)},
                                   {"intercept_mm", number(fit.intercept)},
                                   {"correlation", number(fit.correlation)}}}};
  std::ofstream(fs::path(o.out) / "accuracy.json") << report.dump(2) << "\n";
  std::printf("AP vs distance from the base: slope %s mm/m, correlation %s\n",
              std::isfinite(fit.slope) ? fixed(fit.slope, 4).c_str() : "n/a",
              std::isfinite(fit.correlation) ? fixed(fit.correlation, 3).c_str() : "n/a");
  std::cout << "wrote " << (fs::path(o.out) / "accuracy.csv").string() << " and "
            << (fs::path(o.out) / "accuracy.json").string() << "\n";
  return kOk;
}

}  // namespace

Run add_accuracy_command(CLI::App& app) {
  auto o = std::make_shared<AccuracyOptions>();
  app.add_option("--deployment", o->deployment, "deployment to start (.pbtxt path or a name)")
      ->required();
  app.add_option("--poses", o->poses, "pose set (.pbtxt, see deploy/poses)")->required();
  app.add_option("--cycles", o->cycles, "cycles through every pose (>= 1)")->required();
  app.add_option("-o,--output", o->out, "folder for accuracy.csv, accuracy.json, launch.log");
  app.add_option("--domain", o->domain,
                 "DDS domain id (default: the first free one from 20, claimed machine-wide)")
      ->check(CLI::Range(0u, 232u));
  app.add_option("--robot", o->robot, "robot of the deployment (default: its only one)");
  app.add_option("--settle", o->settle, "s to wait after each goal succeeds (default 0.2)");
  app.add_option("--samples", o->samples, "joint-state samples averaged per pose (default 50)");
  app.add_option("--ready-timeout", o->ready_timeout,
                 "s to wait for the deployment to be ready (default 60)");
  return [o] { return run_accuracy(*o); };
}

}  // namespace armstack::cli
