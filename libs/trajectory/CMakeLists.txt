armstack_add_library(NAME trajectory
  SOURCES src/time_law.cpp src/sampled.cpp
  DEPS Eigen3::Eigen)
