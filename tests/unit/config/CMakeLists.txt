armstack_add_gtest(NAME test_config SOURCES test_robot_config.cpp test_deployment_config.cpp
  DEPS armstack::config)
target_compile_definitions(test_config PRIVATE ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
