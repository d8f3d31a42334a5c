add_subdirectory(ik)
add_subdirectory(latency)
