# bench_ik: closed-form IK (3R all/single branch, five-bar) against KDL's numerical
# solvers on an equivalent KDL chain. KDL is a benchmark-only dependency.
find_package(orocos_kdl QUIET)
if(NOT orocos_kdl_FOUND)
  message(STATUS "bench_ik: orocos_kdl not found (Debian: liborocos-kdl-dev); skipping the IK benchmark")
  return()
endif()

add_executable(bench_ik bench_ik.cpp)
target_include_directories(bench_ik SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_ik PRIVATE armstack::kinematics ${orocos_kdl_LIBRARIES})
armstack_warnings(bench_ik)
