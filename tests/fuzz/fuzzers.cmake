# libFuzzer executables, included from tests/unit/log/CMakeLists.txt when
# ARMSTACK_BUILD_FUZZERS is ON. The library sources are compiled into the
# fuzzer again, instrumented for coverage and with ASan/UBSan; the normal
# armstack_log stays uninstrumented.
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
#         -DARMSTACK_BUILD_FUZZERS=ON -DARMSTACK_PURE_ONLY=ON
#   cmake --build build-fuzz --target fuzz_mcap_reader && build-fuzz/bin/fuzz_mcap_reader
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "ARMSTACK_BUILD_FUZZERS needs clang (libFuzzer); the compiler is "
                  "${CMAKE_CXX_COMPILER_ID}: no fuzz targets built. test_log still runs the "
                  "fuzz entry point over seeded mutations.")
  return()
endif()

get_target_property(_armstack_log_sources armstack_log SOURCES)
get_target_property(_armstack_log_dir armstack_log SOURCE_DIR)
list(TRANSFORM _armstack_log_sources PREPEND "${_armstack_log_dir}/")

add_executable(fuzz_mcap_reader
  ${CMAKE_CURRENT_LIST_DIR}/fuzz_mcap_reader.cpp
  ${_armstack_log_sources})
target_include_directories(fuzz_mcap_reader PRIVATE ${_armstack_log_dir}/include)
target_compile_definitions(fuzz_mcap_reader PRIVATE ARMSTACK_LOG_VERSION="${PROJECT_VERSION}")
target_compile_options(fuzz_mcap_reader PRIVATE
  -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_mcap_reader PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(fuzz_mcap_reader PRIVATE PkgConfig::ZSTD)
