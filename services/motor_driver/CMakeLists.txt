armstack_add_library(NAME service_motor_driver SOURCES src/motor_driver.cpp
  DEPS armstack::service_common armstack::plant)
add_executable(armstack_motor_driver src/main.cpp)
target_link_libraries(armstack_motor_driver PRIVATE armstack::service_motor_driver)
