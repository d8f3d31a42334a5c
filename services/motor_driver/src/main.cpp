#include "armstack/runtime/service_host.hpp"
#include "armstack/services/motor_driver.hpp"

int main(int argc, char** argv) {
  return armstack::runtime::run_services_main(
      argc, argv, "motor_driver",
      {{"motor_driver",
        [](const auto& ctx) { return std::make_unique<armstack::services::MotorDriver>(ctx); },
        {},
        /*fixed_rate_loop=*/true}});
}
