#include "armstack/runtime/service_host.hpp"
#include "armstack/services/ik_service.hpp"

int main(int argc, char** argv) {
  return armstack::runtime::run_services_main(
      argc, argv, "ik",
      {{"ik",
        [](const auto& ctx) { return std::make_unique<armstack::services::IkService>(ctx); },
        {}}});
}
