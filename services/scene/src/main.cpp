// armstack_scene: the scene service in its own process. Its own option
// (--rate) is taken out of argv here; the rest goes to the shared service
// host (--robot, --domain, --dds-config, ...).
#include "armstack/runtime/service_host.hpp"
#include "armstack/services/scene.hpp"

int main(int argc, char** argv) {
  armstack::services::SceneOptions options;
  auto rest = armstack::runtime::take_rate_option(argc, argv, "armstack_scene", options.rate_hz);
  if (!rest) return 2;
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      static_cast<int>(rest->size()), rest->data(), "scene",
      {{"scene",
        [options](const Context& c) {
          return std::make_unique<armstack::services::Scene>(c, options);
        },
        {}}});
}
