// armstack_foxglove: the foxglove service in its own process. Its own
// options are taken out of argv here; the rest goes to the shared service
// host (--robot, --domain, --dds-config, ...).
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "armstack/runtime/service_host.hpp"
#include "armstack/services/foxglove_bridge.hpp"

int main(int argc, char** argv) {
  armstack::services::FoxgloveBridgeOptions options;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "armstack_foxglove: " << flag << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--port") {
      const std::string v = value("--port");
      char* end = nullptr;
      const long port = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || port < 0 || port > 65535) {
        std::cerr << "armstack_foxglove: --port '" << v
                  << "': give a TCP port from 0 to 65535 (0: any free one)\n";
        return 2;
      }
      options.port = static_cast<uint16_t>(port);
    } else if (a == "--address") {
      options.address = value("--address");
    } else if (a == "--topics") {
      options.topics = value("--topics");
    } else if (a == "--exclude") {
      options.exclude = value("--exclude");
    } else if (a == "--no-client-publish") {
      options.client_publish = false;
    } else {
      rest.push_back(argv[i]);
    }
    if (a == "--help" || a == "-h") {
      std::cout << "foxglove options: --port N (default 8765; 0: any free port), --address IP "
                   "(default 127.0.0.1, loopback only), --topics RE (default: every topic), "
                   "--exclude RE, --no-client-publish (clients may not send goals)\n";
    }
  }
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      static_cast<int>(rest.size()), rest.data(), "foxglove",
      {{"foxglove",
        [options](const Context& c) {
          return std::make_unique<armstack::services::Foxglove>(c, options);
        },
        {}}});
}
