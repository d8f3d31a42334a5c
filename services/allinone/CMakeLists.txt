add_executable(armstack_allinone main.cpp)
target_link_libraries(armstack_allinone PRIVATE armstack::service_planner armstack::service_ik
  armstack::service_controller armstack::service_motor_driver armstack::service_gripper)
