add_executable(armstack armstack/main.cpp armstack/planner_commands.cpp armstack/kinematics_commands.cpp
  armstack/launch_command.cpp   armstack/common.cpp)
target_link_libraries(armstack PRIVATE armstack::service_common CLI11::CLI11
  nlohmann_json::nlohmann_json)
armstack_warnings(armstack)
