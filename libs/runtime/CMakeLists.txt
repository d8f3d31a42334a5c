armstack_add_library(NAME runtime
  SOURCES src/stop.cpp src/fixed_rate_loop.cpp src/service_host.cpp src/health.cpp src/topics.cpp
    src/child_process.cpp src/realtime.cpp src/pi_mutex.cpp src/domain_claim.cpp
    src/latency_histogram.cpp src/stall_injector.cpp
  DEPS armstack::dds armstack::config spdlog::spdlog Threads::Threads
  PRIVATE_DEPS CLI11::CLI11)
