cmake_minimum_required(VERSION 3.22)
# C is required: idlc emits C sources for the topic types.
project(armstack VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(ARMSTACK_BUILD_TESTS "Build the unit and integration tests" ON)
option(ARMSTACK_BUILD_BENCHMARKS "Build the benchmarks under bench/" ON)
option(ARMSTACK_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The algorithm libraries need only Eigen; this builds them (and their tests)
# without DDS, Protobuf or spdlog, e.g. to work on the math alone.
option(ARMSTACK_PURE_ONLY "Build only the pure algorithm libraries" OFF)

# Every executable lands in build/bin, libraries in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(ArmstackHelpers)

if(ARMSTACK_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

add_subdirectory(libs/kinematics)
add_subdirectory(libs/trajectory)
add_subdirectory(libs/control)
add_subdirectory(libs/plant)

if(NOT ARMSTACK_PURE_ONLY)
  find_package(CycloneDDS 0.10 REQUIRED)
  find_package(Protobuf REQUIRED)
  find_package(spdlog REQUIRED)
  find_package(CLI11 QUIET)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(idl)
  add_subdirectory(libs/dds)
  add_subdirectory(libs/config)
  add_subdirectory(libs/model)
  add_subdirectory(libs/planning)
  add_subdirectory(libs/runtime)
  add_subdirectory(services)
  add_subdirectory(tools)
endif()

if(ARMSTACK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(ARMSTACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
