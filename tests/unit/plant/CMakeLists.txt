armstack_add_gtest(NAME test_plant
  SOURCES
    test_drive.cpp
    test_arm3r_dynamics.cpp
  DEPS armstack::plant)
