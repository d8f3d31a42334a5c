#include "armstack/runtime/service_host.hpp"
#include "armstack/services/planner.hpp"

int main(int argc, char** argv) {
  return armstack::runtime::run_services_main(
      argc, argv, "planner",
      {{"planner",
        [](const auto& ctx) { return std::make_unique<armstack::services::Planner>(ctx); },
        {}}});
}
