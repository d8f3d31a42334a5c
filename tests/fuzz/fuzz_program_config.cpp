// Robot programs and pose sets (deploy/programs, deploy/poses) from any text,
// checked against the arm3r robot: a ConfigError or nothing, never
// another exception.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armstack/config/program.hpp"
#include "fuzz_support.hpp"

namespace {

const armstack::config::RobotConfig& robot() {
  static const auto r =
      armstack::config::load_robot(armstack::fuzz::source_dir() / "deploy/robots/arm3r.pbtxt");
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armstack::config;
  const std::string text(reinterpret_cast<const char*>(data), size);
  // One corpus for both kinds of file: each parser gets every input.
  for (const bool pose_set : {false, true}) {
    try {
      if (pose_set) {
        (void)parse_pose_set(text, "fuzz.pbtxt", robot());
      } else {
        (void)parse_program(text, "fuzz.pbtxt", robot());
      }
    } catch (const ConfigError&) {
    } catch (const std::exception& e) {
      armstack::fuzz::bug("fuzz_program_config", std::string("not a ConfigError: ") + e.what());
    }
  }
  return 0;
}
