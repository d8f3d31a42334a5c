armstack_add_library(NAME service_gripper SOURCES src/gripper.cpp DEPS armstack::service_common)
add_executable(armstack_gripper src/main.cpp)
target_link_libraries(armstack_gripper PRIVATE armstack::service_gripper)
