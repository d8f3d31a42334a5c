armstack_add_library(NAME service_scene SOURCES src/scene.cpp
  DEPS armstack::service_common armstack::model)
add_executable(armstack_scene src/main.cpp)
target_link_libraries(armstack_scene PRIVATE armstack::service_scene)
armstack_warnings(armstack_scene)
