// Any set of services in one process, sharing one participant (Cyclone
// delivers between them in-process). The same service classes as the
// per-service executables.
#include "armstack/runtime/service_host.hpp"
#include "armstack/services/controller.hpp"
#include "armstack/services/gripper.hpp"
#include "armstack/services/ik_service.hpp"
#include "armstack/services/motor_driver.hpp"
#include "armstack/services/planner.hpp"

namespace services = armstack::services;

int main(int argc, char** argv) {
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      argc, argv, "allinone",
      {
          {"motor_driver",
           [](const Context& c) { return std::make_unique<services::MotorDriver>(c); },
           {},
           /*fixed_rate_loop=*/true},
          {"controller",
           [](const Context& c) { return std::make_unique<services::Controller>(c); },
           {},
           /*fixed_rate_loop=*/true},
          {"ik", [](const Context& c) { return std::make_unique<services::IkService>(c); }, {}},
          {"planner", [](const Context& c) { return std::make_unique<services::Planner>(c); }, {}},
          {"gripper", [](const Context& c) { return std::make_unique<services::Gripper>(c); },
           [](const armstack::config::RobotConfig& r) { return r.proto.has_gripper(); }},
      },
      /*selectable=*/true);
}
