# Shared warning flags for project targets (not for generated code).
function(armstack_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
endfunction()

# armstack_add_library(NAME <name> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates armstack_<name> with alias armstack::<name>; headers live in
# libs/<name>/include/armstack/<name>/.
function(armstack_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(armstack_${ARG_NAME} ${ARG_SOURCES})
  add_library(armstack::${ARG_NAME} ALIAS armstack_${ARG_NAME})
  target_include_directories(armstack_${ARG_NAME} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_link_libraries(armstack_${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(armstack_${ARG_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON
    EXPORT_NAME ${ARG_NAME})
  armstack_warnings(armstack_${ARG_NAME})
  armstack_install_library(armstack_${ARG_NAME})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/include)
    install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  endif()
endfunction()

# A library in the installed package (armstackConfig.cmake gives it as
# armstack::<EXPORT_NAME>).
function(armstack_install_library target)
  install(TARGETS ${target} EXPORT armstackTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# armstack_add_gtest(NAME <name> SOURCES ... DEPS ... [LABELS label] [TIMEOUT s]
#                    [RUN_SERIAL])
# One GoogleTest executable; every TEST becomes its own ctest entry.
# RUN_SERIAL: its tests run with nothing beside them (stress tests whose
# load would starve another test's 1 kHz loops).
function(armstack_add_gtest)
  cmake_parse_arguments(ARG "RUN_SERIAL" "NAME;TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  armstack_warnings(${ARG_NAME})
  if(TARGET armstack_test_pch)
    # Eigen's include path too: a source whose flags the header does not fit
    # includes its headers as text.
    target_link_libraries(${ARG_NAME} PRIVATE Eigen3::Eigen)
    target_precompile_headers(${ARG_NAME} REUSE_FROM armstack_test_pch)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  set(serial FALSE)
  if(ARG_RUN_SERIAL)
    set(serial TRUE)
  endif()
  # gtest_discover_tests (CMake 3.25) writes a list-valued property as
  # separate words: a second label became a property name and TIMEOUT was
  # lost. One label per executable; ctest -L takes a regular expression, so
  # "integration_faults" is selected by -L integration and by -L faults.
  list(LENGTH ARG_LABELS label_count)
  if(label_count GREATER 1)
    message(FATAL_ERROR "${ARG_NAME}: one label (e.g. integration_faults), not ${ARG_LABELS}")
  endif()
  gtest_discover_tests(${ARG_NAME}
    DISCOVERY_TIMEOUT 30
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} RUN_SERIAL ${serial})
endfunction()

# Precompiled headers for the tests: GoogleTest, Eigen and the standard
# headers nearly every test includes, parsed once for all test executables
# (each reuses armstack_test_pch's) instead of once per test source file.
# Off for the fuzz build (clang, instrumented) or with -DARMSTACK_PCH=OFF.
option(ARMSTACK_PCH "Precompile the headers the tests share" ON)
function(armstack_test_precompiled_headers)
  if(NOT ARMSTACK_PCH OR ARMSTACK_BUILD_FUZZERS)
    return()
  endif()
  add_library(armstack_test_pch STATIC ${PROJECT_SOURCE_DIR}/cmake/pch_anchor.cpp)
  target_link_libraries(armstack_test_pch PRIVATE GTest::gtest Eigen3::Eigen)
  armstack_warnings(armstack_test_pch)
  target_precompile_headers(armstack_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Dense>
    <algorithm> <chrono> <cmath> <cstdint> <filesystem> <functional> <map> <memory>
    <optional> <sstream> <string> <thread> <vector>)
endfunction()
