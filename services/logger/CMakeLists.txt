armstack_add_library(NAME service_logger SOURCES src/logger.cpp
  DEPS armstack::service_common armstack::recording)
add_executable(armstack_logger src/main.cpp)
target_link_libraries(armstack_logger PRIVATE armstack::service_logger)
armstack_warnings(armstack_logger)
