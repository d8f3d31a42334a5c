# The project's types (armstack.idl), the ROS 2 messages the ros2_bridge
# speaks (ros2.idl) and Foxglove's scene schemas (foxglove.idl). idlc emits C; idlc_generate() gives an INTERFACE target whose .c would be
# recompiled by every consumer, so compile it here once (PRIVATE) and pass
# on only the generated header's directory and ddsc.
idlc_generate(TARGET armstack_idl_gen FILES armstack.idl ros2.idl foxglove.idl DEFAULT_EXTENSIBILITY final)
add_library(armstack_topics STATIC)
# The generated sources themselves, not the INTERFACE target, so that the
# installed package does not need it.
get_target_property(idl_sources armstack_idl_gen INTERFACE_SOURCES)
target_sources(armstack_topics PRIVATE ${idl_sources})
target_link_libraries(armstack_topics PUBLIC CycloneDDS::ddsc)
target_include_directories(armstack_topics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(armstack_topics PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON
  EXPORT_NAME topics)
add_library(armstack::topics ALIAS armstack_topics)
armstack_install_library(armstack_topics)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/armstack.h ${CMAKE_CURRENT_BINARY_DIR}/ros2.h
  ${CMAKE_CURRENT_BINARY_DIR}/foxglove.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES armstack.idl ros2.idl foxglove.idl DESTINATION ${CMAKE_INSTALL_DATADIR}/armstack/idl)
