// armstack_logger: the logger service in its own process. Its recording
// options are taken out of argv here; the rest goes to the shared service
// host (--robot, --domain, --dds-config, ...).
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "armstack/log/mcap_writer.hpp"
#include "armstack/runtime/service_host.hpp"
#include "armstack/services/logger.hpp"

int main(int argc, char** argv) {
  armstack::services::LoggerOptions options;
  if (const char* dir = std::getenv("ARMSTACK_RECORD_DIR")) options.record_dir = dir;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> const char* {
      if (i + 1 >= argc) {
        std::cerr << "armstack_logger: " << flag << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--record-dir") {
        options.record_dir = value("--record-dir");
      } else if (a == "--topics") {
        options.topics = value("--topics");
      } else if (a == "--exclude") {
        options.exclude = value("--exclude");
      } else if (a == "--compression") {
        const std::string name = value("--compression");
        const auto compression = armstack::log::compression_named(name);
        if (!compression) {
          std::cerr << "armstack_logger: --compression '" << name << "': give lz4, zstd or none\n";
          return 2;
        }
        options.compression = *compression;
      } else if (a == "--split-size") {
        options.split_size_mb = std::stod(value("--split-size"));
      } else if (a == "--split-duration") {
        options.split_duration_s = std::stod(value("--split-duration"));
      } else {
        rest.push_back(argv[i]);
      }
    } catch (const std::exception&) {
      std::cerr << "armstack_logger: bad number for " << a << "\n";
      return 2;
    }
    if (a == "--help" || a == "-h") {
      std::cout << "logger options: --record-dir DIR (default $ARMSTACK_RECORD_DIR or .), "
                   "--topics RE (default <robot>/.*), --exclude RE, --split-size MB, "
                   "--split-duration S, --compression lz4|zstd|none (default lz4)\n";
    }
  }
  using Context = armstack::runtime::ServiceContext;
  return armstack::runtime::run_services_main(
      static_cast<int>(rest.size()), rest.data(), "logger",
      {{"logger",
        [options](const Context& c) {
          return std::make_unique<armstack::services::Logger>(c, options);
        },
        {}}});
}
