armstack_add_gtest(NAME test_trajectory SOURCES test_time_law.cpp test_sampled.cpp DEPS armstack::trajectory)
