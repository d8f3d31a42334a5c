add_subdirectory(ik)
add_subdirectory(latency)
add_subdirectory(record)
