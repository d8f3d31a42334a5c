#include "armstack/config/deployment.hpp"

#include <algorithm>
#include <set>

#include "armstack/config/text_format.hpp"

namespace armstack::config {

namespace {

const std::set<std::string> kServices = {"planner",      "ik",      "controller",
                                         "motor_driver", "gripper", "logger",
                                         "ros2_bridge",  "scene",   "foxglove"};

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : sep) + i;
  return out;
}

}  // namespace

std::filesystem::path resolve_next_to(const std::filesystem::path& deployment,
                                      const std::string& reference) {
  const std::filesystem::path relative = deployment.parent_path() / reference;
  if (std::filesystem::exists(relative)) return std::filesystem::absolute(relative);
  return std::filesystem::absolute(find_robot(reference));
}

LoadedDeployment load_deployment(const std::filesystem::path& path) {
  return parse_deployment(read_text_file(path), path);
}

LoadedDeployment parse_deployment(const std::string& text, const std::filesystem::path& path) {
  LoadedDeployment d;
  d.path = path;
  google::protobuf::TextFormat::ParseInfoTree tree;
  parse_text(text, path.string(), d.proto, &tree);
  const SourceMap map(path.string(), &tree);
  std::string problems;
  const auto add = [&](const std::string& where, const std::string& what) {
    problems += (problems.empty() ? "" : "\n") + where + ": " + what;
  };
  const Deployment& p = d.proto;
  if (p.name().empty()) add(map.file(), "the deployment needs a name: \"…\"");
  if (p.robots_size() == 0) add(map.file(), "list at least one robot: robots: \"arm3r\"");
  std::vector<std::string> robot_order;
  for (int i = 0; i < p.robots_size(); ++i) {
    try {
      RobotConfig robot = load_robot(resolve_next_to(path, p.robots(i)));
      const std::string name = robot.name();
      if (!d.robots.emplace(name, std::move(robot)).second) {
        add(map.where(p, "robots", i), "robot '" + name + "' is listed twice");
      }
      robot_order.push_back(name);
    } catch (const ConfigError& e) {
      add(map.where(p, "robots", i), std::string("robot '") + p.robots(i) + "': " + e.what());
    }
  }
  std::set<std::string> hosts;
  for (int i = 0; i < p.hosts_size(); ++i) {
    if (p.hosts(i).name().empty() || !hosts.insert(p.hosts(i).name()).second) {
      add(map.where(p, "hosts", i), "every host needs a unique name");
    }
  }
  if (!problems.empty()) throw ConfigError(problems);

  // Which services and joints each robot gets, to find what is missing.
  std::map<std::string, std::map<std::string, std::set<uint32_t>>>
      served;  // robot -> service -> joints
  std::set<std::string> names;
  const uint32_t domain = p.dds().domain();
  for (int i = 0; i < p.processes_size(); ++i) {
    const ProcessSpec& spec = p.processes(i);
    const std::string where = map.where(p, "processes", i);
    PlannedProcess planned;
    planned.name = spec.name();
    if (spec.name().empty() || !names.insert(spec.name()).second) {
      add(where, "process " + std::to_string(i + 1) + " needs a unique name");
      continue;
    }
    std::string robot_name = robot_order.front();
    if (spec.has_robot()) {
      const auto it = std::find_if(d.robots.begin(), d.robots.end(), [&](const auto& r) {
        return r.first == spec.robot() || r.second.path.filename() == spec.robot() ||
               r.second.path.stem() == spec.robot();
      });
      if (it == d.robots.end()) {
        add(where, "process '" + spec.name() + "': robot '" + spec.robot() +
                       "' is not in the deployment's robots");
        continue;
      }
      robot_name = it->first;
    }
    const RobotConfig& robot = d.robots.at(robot_name);
    planned.robot_name = robot_name;
    planned.robot_path = robot.path.string();
    planned.host = spec.has_host() ? spec.host() : (p.hosts_size() > 0 ? p.hosts(0).name() : "");
    if (spec.has_host() && !hosts.count(spec.host())) {
      add(where, "process '" + spec.name() + "': host '" + spec.host() + "' is not in hosts { }");
    }
    if (spec.services_size() == 0) add(where, "process '" + spec.name() + "' runs no services");
    for (const auto& s : spec.services()) {
      if (!kServices.count(s)) {
        add(where, "process '" + spec.name() + "': unknown service '" + s +
                       "' (known: planner, ik, controller, motor_driver, gripper, logger, "
                       "ros2_bridge, scene, foxglove)");
      } else if ((s == "logger" || s == "ros2_bridge" || s == "scene" || s == "foxglove") &&
                 spec.services_size() > 1) {
        // The all-in-one host runs the control services; the recorder and
        // the views have processes of their own.
        add(where, "process '" + spec.name() + "': the " + s + " runs in a process of its own");
      } else if (s == "ros2_bridge" && p.has_security()) {
        add(where, "process '" + spec.name() +
                       "': the ros2_bridge speaks ROS 2's plain topics, which this "
                       "deployment's DDS Security would refuse; run it in a deployment "
                       "without security { }");
      } else if (s == "gripper" && !robot.proto.has_gripper()) {
        add(where, "process '" + spec.name() + "': robot '" + robot_name + "' has no gripper");
      }
      planned.services.push_back(s);
    }
    for (uint32_t j : spec.joints()) {
      if (j >= robot.joint_count()) {
        add(where, "process '" + spec.name() + "': robot '" + robot_name + "' has no joint " +
                       std::to_string(j));
      }
      planned.joints.push_back(j);
    }
    for (const auto& s : planned.services) {
      auto& joints = served[robot_name][s];
      const bool per_joint = s == "controller" || s == "motor_driver";
      std::vector<uint32_t> mine = planned.joints;
      if (mine.empty() || !per_joint) {
        mine.clear();
        for (uint32_t j = 0; j < robot.joint_count(); ++j) mine.push_back(j);
      }
      for (uint32_t j : mine) {
        if (!joints.insert(j).second && per_joint) {
          add(where, "process '" + spec.name() + "': joint " + std::to_string(j) + " of '" +
                         robot_name + "' already has a " + s);
        }
      }
    }
    planned.executable =
        planned.services.size() == 1 ? "armstack_" + planned.services.front() : "armstack_allinone";
    planned.arguments = {"--robot", planned.robot_path, "--domain", std::to_string(domain)};
    if (planned.services.size() > 1) {
      planned.arguments.insert(planned.arguments.end(),
                               {"--services", join(planned.services, ",")});
    }
    for (const auto& q : p.dds().qos())
      planned.arguments.insert(planned.arguments.end(), {"--qos", q});
    if (!planned.joints.empty()) {
      std::vector<std::string> js;
      for (uint32_t j : planned.joints) js.push_back(std::to_string(j));
      planned.arguments.insert(planned.arguments.end(), {"--joints", join(js, ",")});
    }
    for (const auto& a : spec.arguments()) {
      static const std::set<std::string> kPlanned = {"--robot",    "--domain",  "--services",
                                                     "--joints",   "--qos",     "--dds-config",
                                                     "--security", "--identity"};
      if (kPlanned.count(a.substr(0, a.find('=')))) {
        add(where, "process '" + spec.name() + "': arguments: '" + a +
                       "' is set from the deployment (robots, dds, services, joints, security): "
                       "remove it");
      }
      planned.arguments.push_back(a);
    }
    d.processes.push_back(std::move(planned));
  }
  for (const auto& [name, robot] : d.robots) {
    for (const std::string s : {"planner", "ik", "controller", "motor_driver"}) {
      const auto& joints = served[name][s];
      if (joints.size() < robot.joint_count()) {
        add(map.file(), "robot '" + name + "' has no " + s +
                            (joints.empty() ? "" : " for some of its joints") +
                            ": add a process running it");
      }
    }
  }
  if (!problems.empty()) throw ConfigError(problems);
  return d;
}

}  // namespace armstack::config
