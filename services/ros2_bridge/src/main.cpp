// armstack_ros2_bridge: the ros2_bridge service in its own process. Its own option
// (--rate) is taken out of argv here; the rest goes to the shared service
// host (--robot, --domain, --dds-config, ...).
#include "armstack/runtime/service_host.hpp"
#include "armstack/services/ros2_bridge.hpp"

int main(int argc, char** argv) {
  armstack::services::Ros2BridgeOptions options;
  auto rest =
      armstack::runtime::take_rate_option(argc, argv, "armstack_ros2_bridge", options.rate_hz);
  if (!rest) return 2;
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      static_cast<int>(rest->size()), rest->data(), "ros2_bridge",
      {{"ros2_bridge",
        [options](const Context& c) {
          return std::make_unique<armstack::services::Ros2Bridge>(c, options);
        },
        {}}});
}
