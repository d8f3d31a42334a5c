armstack_add_library(NAME service_ros2_bridge SOURCES src/ros2_bridge.cpp
  DEPS armstack::service_common armstack::model)
add_executable(armstack_ros2_bridge src/main.cpp)
target_link_libraries(armstack_ros2_bridge PRIVATE armstack::service_ros2_bridge)
armstack_warnings(armstack_ros2_bridge)
