armstack_add_gtest(NAME test_runtime SOURCES test_runtime.cpp DEPS armstack::runtime)
