# bench_soak: per_service_logged with goals and programs in a loop; memory,
# descriptors and CPU of every process sampled each second.
if(NOT TARGET armstack::launch)
  message(STATUS "bench_soak: needs the DDS services (not a pure build); skipping")
  return()
endif()

add_executable(bench_soak bench_soak.cpp)
target_link_libraries(bench_soak PRIVATE armstack_bench_support armstack::launch
  nlohmann_json::nlohmann_json CLI11::CLI11)
armstack_warnings(bench_soak)
add_dependencies(bench_soak armstack armstack_planner armstack_ik armstack_controller
  armstack_motor_driver armstack_gripper armstack_logger)
