# Unit and seeded property tests for armstack::kinematics.
armstack_add_gtest(NAME test_kinematics
  SOURCES test_arm3r.cpp test_fivebar.cpp
  DEPS armstack::kinematics
  TIMEOUT 60)

# >= 1e6 seeded random configurations per robot (ARMSTACK_PROPERTY_SAMPLES may lower the
# count for sanitizer builds).
armstack_add_gtest(NAME test_kinematics_properties
  SOURCES test_properties.cpp
  DEPS armstack::kinematics
  TIMEOUT 300)

# Its own binary: it replaces operator new to count allocations.
armstack_add_gtest(NAME test_kinematics_allocations
  SOURCES test_allocations.cpp
  DEPS armstack::kinematics
  TIMEOUT 60)
