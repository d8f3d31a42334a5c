# Generated explicitly: protobuf_generate() and protoc disagree about the
# output path when the .proto lives below an import directory.
set(proto_dir ${CMAKE_CURRENT_SOURCE_DIR}/proto)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
add_custom_command(
  OUTPUT ${gen_dir}/armstack/config/robot.pb.cc ${gen_dir}/armstack/config/robot.pb.h
  COMMAND protobuf::protoc --cpp_out=${gen_dir} -I ${proto_dir} ${proto_dir}/armstack/config/robot.proto
  DEPENDS ${proto_dir}/armstack/config/robot.proto protobuf::protoc
  COMMENT "protoc robot.proto")
add_library(armstack_config_proto STATIC ${gen_dir}/armstack/config/robot.pb.cc)
target_include_directories(armstack_config_proto PUBLIC ${gen_dir})
target_link_libraries(armstack_config_proto PUBLIC protobuf::libprotobuf)
set_target_properties(armstack_config_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

armstack_add_library(NAME config
  SOURCES src/text_format.cpp src/robot.cpp
  DEPS armstack_config_proto armstack::kinematics armstack::plant armstack::control)
target_compile_definitions(armstack_config PRIVATE
  ARMSTACK_SOURCE_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/deploy/robots")
