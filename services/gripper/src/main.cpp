#include "armstack/runtime/service_host.hpp"
#include "armstack/services/gripper.hpp"

int main(int argc, char** argv) {
  return armstack::runtime::run_services_main(
      argc, argv, "gripper",
      {{"gripper",
        [](const auto& ctx) { return std::make_unique<armstack::services::Gripper>(ctx); },
        {}}});
}
