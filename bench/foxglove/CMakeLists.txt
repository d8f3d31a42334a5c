# bench_foxglove: the Foxglove bridge's throughput and added latency against
# a direct DDS reader of the same joint states in the same run.
if(NOT TARGET armstack::service_foxglove)
  message(STATUS "bench_foxglove: needs DDS (not a pure build); skipping")
  return()
endif()
# The client side on websocketpp, which compiles as C++17 only.
add_library(bench_foxglove_probe STATIC ws_probe.cpp)
set_target_properties(bench_foxglove_probe PROPERTIES CXX_STANDARD 17)
target_include_directories(bench_foxglove_probe SYSTEM PRIVATE
  ${WEBSOCKETPP_INCLUDE_DIR} ${ASIO_INCLUDE_DIR})
target_compile_definitions(bench_foxglove_probe PRIVATE ASIO_STANDALONE)
target_link_libraries(bench_foxglove_probe PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
armstack_warnings(bench_foxglove_probe)

add_executable(bench_foxglove bench_foxglove.cpp)
target_link_libraries(bench_foxglove PRIVATE armstack_bench_support armstack::service_foxglove
  bench_foxglove_probe nlohmann_json::nlohmann_json)
armstack_warnings(bench_foxglove)
