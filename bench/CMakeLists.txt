add_subdirectory(ik)
