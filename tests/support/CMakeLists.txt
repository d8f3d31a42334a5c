add_library(armstack_test_support STATIC src/process.cpp src/test_domain.cpp src/joint_states.cpp src/wake_probe.cpp
  src/service_chain.cpp)
add_library(armstack::test_support ALIAS armstack_test_support)
target_include_directories(armstack_test_support PUBLIC include)
target_link_libraries(armstack_test_support PUBLIC armstack::service_common armstack::launch GTest::gtest)
target_compile_definitions(armstack_test_support PUBLIC
  ARMSTACK_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ARMSTACK_TEST_OUTPUT_DIR="${PROJECT_BINARY_DIR}/test-output")
armstack_warnings(armstack_test_support)
