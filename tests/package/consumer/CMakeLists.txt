# A user's own service, built out of tree against an installed armstack:
#   cmake -S tests/package/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
cmake_minimum_required(VERSION 3.22)
project(armstack_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(armstack 0.1 REQUIRED)
add_executable(arm_watcher arm_watcher.cpp)
target_link_libraries(arm_watcher PRIVATE armstack::service_common armstack::model)
