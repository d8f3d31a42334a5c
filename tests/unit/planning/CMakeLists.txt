armstack_add_gtest(NAME test_planning SOURCES test_motion_planner.cpp DEPS armstack::planning)
target_compile_definitions(test_planning PRIVATE ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
