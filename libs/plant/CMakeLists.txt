# armstack::plant — pure simulation models (no DDS, no logging): geared DC motor
# drive (libs/plant/src/drive.cpp) and 3R arm rigid-body dynamics.
armstack_add_library(NAME plant
  SOURCES
    src/drive.cpp
    src/arm3r_dynamics.cpp
  DEPS Eigen3::Eigen)
