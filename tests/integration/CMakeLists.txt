armstack_add_gtest(NAME test_integration_goal SOURCES test_goal_pipeline.cpp
  DEPS armstack::test_support nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 120)
# The services and the CLI must be built before these tests run.
add_dependencies(test_integration_goal armstack armstack_planner armstack_ik armstack_controller armstack_gripper armstack_allinone
  armstack_motor_driver)

armstack_add_gtest(NAME test_integration_cli SOURCES test_cli.cpp
  DEPS armstack::test_support nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_integration_cli armstack)

armstack_add_gtest(NAME test_integration_motion SOURCES test_motion.cpp
  DEPS armstack::test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 120)
add_dependencies(test_integration_motion armstack armstack_planner armstack_ik armstack_controller
  armstack_motor_driver armstack_gripper)

armstack_add_gtest(NAME test_integration_deployments SOURCES test_deployments.cpp
  DEPS armstack::test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 180)
add_dependencies(test_integration_deployments armstack armstack_planner armstack_ik
  armstack_controller armstack_motor_driver armstack_gripper armstack_allinone)

armstack_add_gtest(NAME test_integration_control SOURCES test_control.cpp
  DEPS armstack::test_support nlohmann_json::nlohmann_json LABELS integration TIMEOUT 120)
add_dependencies(test_integration_control armstack armstack_planner armstack_ik
  armstack_controller armstack_motor_driver)
