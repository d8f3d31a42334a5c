armstack_add_library(NAME trajectory
  SOURCES src/time_law.cpp src/trapezoidal.cpp src/s_curve.cpp src/synchronize.cpp
          src/path.cpp src/blended_path.cpp src/limit_check.cpp src/sampled.cpp
  DEPS Eigen3::Eigen)
