# The closed-loop tests drive the real plant model (armstack::plant).
armstack_add_gtest(NAME test_control
  SOURCES
    test_joint_controller.cpp
  DEPS armstack::control armstack::plant)
