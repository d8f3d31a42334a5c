armstack_add_gtest(NAME test_dds SOURCES test_dds.cpp DEPS armstack::dds armstack::test_support)
