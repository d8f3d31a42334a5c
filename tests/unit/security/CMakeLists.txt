armstack_add_gtest(NAME test_security SOURCES test_security.cpp DEPS armstack::security)
armstack_add_gtest(NAME test_secure_dds SOURCES test_secure_dds.cpp
  DEPS armstack::dds armstack::test_support)
