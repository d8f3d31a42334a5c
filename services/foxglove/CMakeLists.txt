armstack_add_library(NAME service_foxglove SOURCES src/foxglove_bridge.cpp
  DEPS armstack::service_common armstack::foxglove_ws armstack::recording armstack::replay)
add_executable(armstack_foxglove src/main.cpp)
target_link_libraries(armstack_foxglove PRIVATE armstack::service_foxglove)
armstack_warnings(armstack_foxglove)
