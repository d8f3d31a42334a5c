# The coupled-plant tests close the loop with the real joint controller.
armstack_add_gtest(NAME test_plant
  SOURCES
    test_drive.cpp
    test_arm3r_dynamics.cpp
    test_fivebar_dynamics.cpp
    test_arm_plant.cpp
  DEPS armstack::plant armstack::kinematics armstack::control)
