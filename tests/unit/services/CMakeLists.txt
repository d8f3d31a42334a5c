armstack_add_gtest(NAME test_services SOURCES test_control_log.cpp
  DEPS armstack::service_controller)
