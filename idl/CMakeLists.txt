# The project's types (armstack.idl) and the ROS 2 messages the ros2_bridge
# speaks (ros2.idl). idlc emits C; idlc_generate() gives an INTERFACE target whose .c would be
# recompiled by every consumer, so compile it here once (PRIVATE) and pass
# on only the generated header's directory and ddsc.
idlc_generate(TARGET armstack_idl_gen FILES armstack.idl ros2.idl DEFAULT_EXTENSIBILITY final)
add_library(armstack_topics STATIC)
target_link_libraries(armstack_topics PRIVATE armstack_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(armstack_topics PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(armstack_topics PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
add_library(armstack::topics ALIAS armstack_topics)
