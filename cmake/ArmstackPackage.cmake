# `cmake --install build --prefix P` installs the libraries, their headers,
# the generated topic and config headers, the IDL, the executables and the
# shipped deployments, with P/lib/cmake/armstack/armstackConfig.cmake:
# find_package(armstack) gives armstack::kinematics, armstack::dds,
# armstack::runtime, … (README "Your own service").
include(CMakePackageConfigHelpers)

install(TARGETS armstack armstack_planner armstack_ik armstack_controller armstack_motor_driver
  armstack_gripper armstack_allinone armstack_logger armstack_ros2_bridge armstack_scene
  armstack_foxglove
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/deploy/ DESTINATION ${CMAKE_INSTALL_DATADIR}/armstack/deploy
  PATTERN "keystore" EXCLUDE)

set(package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/armstack)
install(EXPORT armstackTargets NAMESPACE armstack:: DESTINATION ${package_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/armstackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/armstackConfig.cmake INSTALL_DESTINATION ${package_dir}
  PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/armstackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/armstackConfig.cmake
  ${PROJECT_BINARY_DIR}/armstackConfigVersion.cmake DESTINATION ${package_dir})
