#include "armstack/launch/chain.hpp"

#include <fstream>

namespace armstack::launch {

namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

config::LoadedDeployment chain_deployment(const ChainSpec& spec,
                                          const std::filesystem::path& path) {
  std::vector<std::string> services = {"motor_driver", "controller", "ik", "planner"};
  if (spec.gripper) services.emplace_back("gripper");
  std::string text = "name: \"chain\"\nrobots: " + quoted(spec.robot_path) +
                     "\nrestart { max_restarts: " + std::to_string(spec.max_restarts) + " }\n";
  const auto process = [&](const std::string& name, const std::vector<std::string>& runs) {
    text += "processes { name: " + quoted(name);
    for (const auto& s : runs) text += " services: " + quoted(s);
    if (const auto it = spec.arguments.find(name); it != spec.arguments.end()) {
      for (const auto& a : it->second) text += " arguments: " + quoted(a);
    }
    text += " }\n";
  };
  if (spec.all_in_one) {
    process("allinone", services);
  } else {
    for (const auto& s : services) process(s, {s});
  }
  if (!path.parent_path().empty()) std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
  return config::parse_deployment(text, path);
}

}  // namespace armstack::launch
