armstack_add_library(NAME dyntype
  SOURCES src/error.cpp src/model.cpp src/typeobject.cpp src/idl_writer.cpp src/idl_parser.cpp src/cdr.cpp
  DEPS CycloneDDS::ddsc nlohmann_json::nlohmann_json)
