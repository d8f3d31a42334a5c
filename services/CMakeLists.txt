# Each service: a library with the service class (so an all-in-one process
# can host it) and a thin executable armstack_<service>.
add_subdirectory(common)
foreach(service planner ik controller motor_driver gripper allinone logger ros2_bridge scene foxglove)
  add_subdirectory(${service})
endforeach()
