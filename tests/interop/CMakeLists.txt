# Other DDS stacks: the project's IDL through eProsima's fastddsgen, and a
# Fast DDS program (tests/interop/fastdds_peer.cpp) built from the project's
# and ROS 2's IDL with Debian's fastddsgen + libfastrtps-dev (scripts/setup
# installs both), run against armstack deployments.
armstack_add_gtest(NAME test_interop SOURCES test_portable_idl.cpp
  DEPS armstack::test_support LABELS integration TIMEOUT 180)

find_program(FASTDDSGEN fastddsgen)
find_package(fastrtps QUIET)
if(NOT FASTDDSGEN OR NOT fastrtps_FOUND)
  message(WARNING "fastddsgen or Fast DDS (libfastrtps-dev) missing: the Fast DDS interop and "
                  "ROS 2 tests will skip; scripts/setup installs them")
  return()
endif()

set(generated ${CMAKE_CURRENT_BINARY_DIR}/fastdds)
set(fastdds_sources)
foreach(idl armstack ros2)
  list(APPEND fastdds_sources ${generated}/${idl}.cxx ${generated}/${idl}PubSubTypes.cxx)
endforeach()
add_custom_command(OUTPUT ${fastdds_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated}
  # -t: its preprocessed copies go here, not into /tmp; -XX:-UsePerfData: its
  # JVM leaves no /tmp/hsperfdata_<user> either
  COMMAND ${CMAKE_COMMAND} -E env JAVA_TOOL_OPTIONS=-XX:-UsePerfData
    ${FASTDDSGEN} -replace -t ${generated} -d ${generated} ${PROJECT_SOURCE_DIR}/idl/armstack.idl
  COMMAND ${CMAKE_COMMAND} -E env JAVA_TOOL_OPTIONS=-XX:-UsePerfData
    ${FASTDDSGEN} -replace -t ${generated} -d ${generated} ${PROJECT_SOURCE_DIR}/idl/ros2.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/armstack.idl ${PROJECT_SOURCE_DIR}/idl/ros2.idl
  COMMENT "fastddsgen: idl/armstack.idl and idl/ros2.idl for the Fast DDS peer")
add_executable(fastdds_peer fastdds_peer.cpp ${fastdds_sources})
target_include_directories(fastdds_peer PRIVATE ${generated})
target_link_libraries(fastdds_peer PRIVATE fastrtps fastcdr nlohmann_json::nlohmann_json)
# The generated code is eProsima's: compiled without the project's warnings.
set_source_files_properties(${fastdds_sources} PROPERTIES COMPILE_OPTIONS "-w")

armstack_add_gtest(NAME test_interop_fastdds SOURCES test_fastdds.cpp test_ros2_bridge.cpp
  DEPS armstack::test_support armstack::model nlohmann_json::nlohmann_json
  LABELS integration TIMEOUT 240)
add_dependencies(test_interop_fastdds fastdds_peer armstack armstack_ros2_bridge
  armstack_planner armstack_ik armstack_controller armstack_motor_driver armstack_gripper)
