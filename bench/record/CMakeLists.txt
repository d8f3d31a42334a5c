# bench_record: sustained recording throughput of the Recorder (libs/recording)
# against a minimal raw Cyclone reader, both fed by a forked publisher.
if(NOT TARGET armstack::recording)
  message(STATUS "bench_record: needs DDS (not a pure build); skipping")
  return()
endif()

# Its own payload type, compiled once like idl/.
idlc_generate(TARGET bench_record_idl_gen FILES bench.idl DEFAULT_EXTENSIBILITY final)
add_library(bench_record_topics STATIC)
target_link_libraries(bench_record_topics PRIVATE bench_record_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(bench_record_topics PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
set_target_properties(bench_record_topics PROPERTIES LINKER_LANGUAGE C)

add_executable(bench_record bench_record.cpp)
target_link_libraries(bench_record PRIVATE armstack_bench_support armstack::recording
  armstack::replay armstack::runtime bench_record_topics nlohmann_json::nlohmann_json
  Threads::Threads)
target_compile_definitions(bench_record PRIVATE ARMSTACK_BINARY_DIR="${PROJECT_BINARY_DIR}")
armstack_warnings(bench_record)
