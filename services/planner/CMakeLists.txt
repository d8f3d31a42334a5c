armstack_add_library(NAME service_planner SOURCES src/planner.cpp
  DEPS armstack::service_common armstack::planning)
add_executable(armstack_planner src/main.cpp)
target_link_libraries(armstack_planner PRIVATE armstack::service_planner)
