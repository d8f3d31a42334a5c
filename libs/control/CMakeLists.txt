# armstack::control — pure per-joint controllers (no DDS, no logging).
armstack_add_library(NAME control
  SOURCES
    src/joint_controller.cpp)
