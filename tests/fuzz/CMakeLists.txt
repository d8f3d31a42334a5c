# Fuzz targets: each tests/fuzz/<name>.cpp defines LLVMFuzzerTestOneInput.
# - Always (with the tests): <name>_replay runs every file of
#   corpus/<name>/ through it, as the ctest FuzzCorpus.<name>, with any compiler.
# - With ARMSTACK_BUILD_FUZZERS (the `fuzz` preset, clang): <name> is the
#   libFuzzer executable; the whole build is then instrumented (see the
#   top-level CMakeLists.txt). Run each for 60 s with scripts/fuzz.
set(ARMSTACK_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

function(armstack_fuzz_target name)
  cmake_parse_arguments(F "" "TIMEOUT" "DEPS" ${ARGN})
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  if(ARMSTACK_BUILD_TESTS)
    add_executable(${name}_replay ${CMAKE_CURRENT_SOURCE_DIR}/replay_corpus.cpp ${source})
    target_link_libraries(${name}_replay PRIVATE ${F_DEPS})
    target_compile_definitions(${name}_replay PRIVATE ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    armstack_warnings(${name}_replay)
    add_test(NAME FuzzCorpus.${name}
             COMMAND ${name}_replay ${ARMSTACK_FUZZ_CORPUS}/${name})
    if(F_TIMEOUT)
      set_tests_properties(FuzzCorpus.${name} PROPERTIES TIMEOUT ${F_TIMEOUT})
    endif()
  endif()
  if(ARMSTACK_BUILD_FUZZERS)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE ${F_DEPS})
    target_compile_definitions(${name} PRIVATE ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endif()
endfunction()

armstack_fuzz_target(fuzz_mcap_reader DEPS armstack::log)
if(NOT ARMSTACK_PURE_ONLY)
  armstack_fuzz_target(fuzz_robot_config DEPS armstack::config)
  armstack_fuzz_target(fuzz_program_config DEPS armstack::config)
  armstack_fuzz_target(fuzz_deployment_config DEPS armstack::config)
  armstack_fuzz_target(fuzz_idl DEPS armstack::dyntype)
  armstack_fuzz_target(fuzz_cdr DEPS armstack::dyntype)
  armstack_fuzz_target(fuzz_service_handlers TIMEOUT 120
    DEPS armstack::service_planner armstack::service_ik armstack::service_controller
         armstack::service_motor_driver armstack::service_gripper)
  if(ARMSTACK_BUILD_TESTS)
    # Regenerates the CDR and service-handler seeds from Cyclone's own serializer.
    add_executable(fuzz_make_seeds make_seeds.cpp)
    target_link_libraries(fuzz_make_seeds PRIVATE armstack::dds armstack::dyntype armstack::runtime)
    target_compile_definitions(fuzz_make_seeds PRIVATE ARMSTACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    armstack_warnings(fuzz_make_seeds)
  endif()
endif()
