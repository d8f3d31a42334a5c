# Robot-aware motion planning: time laws and paths (libs/trajectory) applied
# to a configured robot (libs/model), with IK along the path and limit
# checks. No DDS: the planner service is a thin layer over this.
armstack_add_library(NAME planning
  SOURCES src/motion_planner.cpp src/boundary_quintic.cpp
  DEPS armstack::model armstack::trajectory
  PRIVATE_DEPS fmt::fmt)
