// armstack_scene: the scene service (the arm for Foxglove) in its own process. Its own
// option (--rate) is taken out of argv here; the rest goes to the shared
// service host (--robot, --domain, --dds-config, ...).
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "armstack/runtime/service_host.hpp"
#include "armstack/services/scene.hpp"

int main(int argc, char** argv) {
  armstack::services::SceneOptions options;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rate") {
      if (i + 1 >= argc) {
        std::cerr << "armstack_scene: --rate needs a value: messages per second, or 0 for "
                     "every control tick\n";
        return 2;
      }
      char* end = nullptr;
      options.rate_hz = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0' || !(options.rate_hz >= 0) || options.rate_hz > 1e6) {
        std::cerr << "armstack_scene: --rate '" << argv[i]
                  << "': give messages per second from 0 (every control tick) to 1000000\n";
        return 2;
      }
      continue;
    }
    if (a == "--help" || a == "-h") {
      std::cout << "scene options: --rate HZ transforms per second (default 50; "
                   "0: every control tick)\n";
    }
    rest.push_back(argv[i]);
  }
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      static_cast<int>(rest.size()), rest.data(), "scene",
      {{"scene",
        [options](const Context& c) {
          return std::make_unique<armstack::services::Scene>(c, options);
        },
        {}}});
}
