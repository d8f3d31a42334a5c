#include "armstack/runtime/service_host.hpp"
#include "armstack/services/controller.hpp"

int main(int argc, char** argv) {
  return armstack::runtime::run_services_main(
      argc, argv, "controller",
      {{"controller",
        [](const auto& ctx) { return std::make_unique<armstack::services::Controller>(ctx); },
        {},
        /*fixed_rate_loop=*/true}});
}
