armstack_add_library(NAME fault_matrix
  SOURCES src/fault_matrix.cpp
  DEPS armstack::launch armstack::dds armstack::runtime armstack::log
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
