# The installed package: `cmake --install` into a temporary prefix, then a
# user's service (consumer/) configured with find_package(armstack), built
# and run against a deployment.
armstack_add_gtest(NAME test_package SOURCES test_package.cpp
  DEPS armstack::test_support LABELS integration TIMEOUT 300)
target_compile_definitions(test_package PRIVATE
  ARMSTACK_BUILD_DIR="${PROJECT_BINARY_DIR}" ARMSTACK_CMAKE="${CMAKE_COMMAND}")
