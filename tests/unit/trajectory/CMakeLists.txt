armstack_add_gtest(NAME test_trajectory
  SOURCES test_time_law.cpp test_sampled.cpp test_time_law_families.cpp test_paths.cpp
          test_limit_check.cpp
  DEPS armstack::trajectory)
