# bench_faults: the fault matrix (libs/fault_matrix) measured, one line per
# scenario: detection, safe arm, final status, restart, next goal.
if(NOT TARGET armstack::fault_matrix)
  message(STATUS "bench_faults: needs the DDS services (not a pure build); skipping")
  return()
endif()

add_executable(bench_faults bench_faults.cpp)
target_link_libraries(bench_faults PRIVATE armstack_bench_support armstack::fault_matrix
  nlohmann_json::nlohmann_json CLI11::CLI11)
armstack_warnings(bench_faults)
add_dependencies(bench_faults armstack armstack_planner armstack_ik armstack_controller
  armstack_motor_driver armstack_gripper armstack_allinone armstack_logger)
