# bench_loop: period jitter and CPU of the 1 kHz controller and driver loops,
# idle and with the other core loaded, against a bare loop in the same run.
if(NOT TARGET armstack::service_common)
  message(STATUS "bench_loop: needs the DDS services (not a pure build); skipping")
  return()
endif()

add_executable(bench_loop bench_loop.cpp)
target_link_libraries(bench_loop PRIVATE armstack_bench_support armstack::service_controller armstack::launch
  nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
armstack_warnings(bench_loop)
add_dependencies(bench_loop armstack armstack_motor_driver armstack_controller armstack_ik
  armstack_planner)
