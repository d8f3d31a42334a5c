armstack_add_library(NAME service_ik SOURCES src/ik_service.cpp DEPS armstack::service_common)
add_executable(armstack_ik src/main.cpp)
target_link_libraries(armstack_ik PRIVATE armstack::service_ik)
