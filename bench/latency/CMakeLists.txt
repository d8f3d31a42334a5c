# bench_latency: goal -> first motor command through the running stack (per hop),
# against a two-process Cyclone DDS ping-pong floor measured in the same run.
# It starts `armstack launch` itself, so it needs the services and the CLI built.
if(NOT TARGET armstack::service_common)
  message(STATUS "bench_latency: needs the DDS services (not a pure build); skipping")
  return()
endif()

add_executable(bench_latency bench_latency.cpp)
target_link_libraries(bench_latency PRIVATE armstack_bench_support armstack::service_common armstack::launch armstack::planning nlohmann_json::nlohmann_json
  Threads::Threads)
armstack_warnings(bench_latency)
