# Extra topic types for the dyntype tests, compiled once like idl/.
idlc_generate(TARGET dyntype_test_idl_gen FILES dyntest.idl DEFAULT_EXTENSIBILITY final)
add_library(dyntype_test_topics STATIC)
target_link_libraries(dyntype_test_topics PRIVATE dyntype_test_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(dyntype_test_topics PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(dyntype_test_topics PROPERTIES LINKER_LANGUAGE C)

armstack_add_gtest(NAME test_dyntype
  SOURCES test_idl.cpp test_typeobject.cpp test_cdr.cpp
  DEPS armstack::dyntype armstack::topics armstack::dds armstack::test_support dyntype_test_topics)

# The remote writer test_dyntype starts.
add_executable(dyntype_publisher publisher.cpp)
target_link_libraries(dyntype_publisher PRIVATE armstack::dds)
armstack_warnings(dyntype_publisher)
add_dependencies(test_dyntype dyntype_publisher)
