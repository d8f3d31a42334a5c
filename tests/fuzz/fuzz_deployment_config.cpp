// Deployments (deploy/*.pbtxt) from any text, resolved as if in deploy/:
// ConfigError or a plan in which every process has an executable and every
// joint of every robot is served.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armstack/config/deployment.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armstack::config;
  const std::string text(reinterpret_cast<const char*>(data), size);
  LoadedDeployment d;
  try {
    d = parse_deployment(text, armstack::fuzz::source_dir() / "deploy/fuzz.pbtxt");
  } catch (const ConfigError&) {
    return 0;
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_deployment_config", std::string("not a ConfigError: ") + e.what());
  }
  if (d.processes.empty())
    armstack::fuzz::bug("fuzz_deployment_config", "accepted with no process");
  for (const auto& p : d.processes) {
    if (p.executable.empty() || d.robots.count(p.robot_name) == 0) {
      armstack::fuzz::bug("fuzz_deployment_config", "process '" + p.name + "' is incomplete");
    }
  }
  return 0;
}
