# libFuzzer harnesses (clang-14 -fsanitize=fuzzer, Debian's libclang-rt-14-dev) for the readers of
# untrusted files. Built with clang directly (the project's compiler may be gcc), with the reader's
# sources compiled in so the fuzzer sees their coverage. Two tests per harness:
#   fuzz_NAME_regressions (unit)  replays every seed and every input that ever failed, once
#   fuzz_NAME             (slow)  a bounded fuzzing run (WINGMAN_FUZZ_SECONDS, default 20)
find_program(WINGMAN_CLANGXX NAMES clang++-14 clang++)
if(NOT WINGMAN_CLANGXX)
  message(STATUS "tests/fuzz: clang++ not found (Debian clang-14), fuzz harnesses not built")
  return()
endif()
set(WINGMAN_FUZZ_SECONDS 20 CACHE STRING "seconds of each bounded fuzzing run (ctest fuzz_*)")

# wingman_add_fuzzer(NAME SOURCES a.cpp ... LIBS -lfoo ... TARGETS target...)
# TARGETS: CMake targets whose include directories the harness needs (nothing is linked from them).
function(wingman_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS;TARGETS" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/${name}_fuzzer)
  set(includes -I${PROJECT_SOURCE_DIR} -I${CMAKE_BINARY_DIR}/generated)
  foreach(t ${F_TARGETS})
    get_target_property(dirs ${t} INTERFACE_INCLUDE_DIRECTORIES)
    foreach(d ${dirs})
      list(APPEND includes -I${d})
    endforeach()
  endforeach()
  add_custom_command(OUTPUT ${out}
    COMMAND ${WINGMAN_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -w ${includes}
            -MD -MF ${out}.d ${F_SOURCES} ${F_LIBS} -o ${out}
    DEPFILE ${out}.d
    DEPENDS ${F_SOURCES}
    COMMAND_EXPAND_LISTS
    COMMENT "clang++ libFuzzer harness ${name}_fuzzer"
    VERBATIM)
  add_custom_target(wingman_fuzz_${name} ALL DEPENDS ${out})
  set(src ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME fuzz_${name}_regressions
    COMMAND ${out} -runs=0 ${src}/regressions/${name} ${src}/corpus/${name})
  add_test(NAME fuzz_${name}
    COMMAND ${src}/run-fuzzer ${out} ${name} ${WINGMAN_FUZZ_SECONDS}
            ${CMAKE_CURRENT_BINARY_DIR}/work/${name})
  set_tests_properties(fuzz_${name}_regressions PROPERTIES LABELS unit TIMEOUT 120)
  set_tests_properties(fuzz_${name} PROPERTIES LABELS slow TIMEOUT 300)
endfunction()

# The config reader: ResolveConfig<AppConfig> on a YAML file (common/config.h).
wingman_add_fuzzer(config
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/config_fuzz.cpp ${PROJECT_SOURCE_DIR}/common/config.cpp
  LIBS -lyaml-cpp
  TARGETS wingman_common Eigen3::Eigen)

# The map readers: box lists (YAML, JSON), OctoMap .bt, Wingman raw (planner/maps.h).
wingman_add_fuzzer(map
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/map_fuzz.cpp ${PROJECT_SOURCE_DIR}/planner/maps.cpp
          ${PROJECT_SOURCE_DIR}/planner/voxel_map.cpp
  LIBS -lyaml-cpp -loctomap -loctomath
  TARGETS wingman_common Eigen3::Eigen)


# The training-state checkpoint reader: StateFile::Decode and the Restore* functions a resumed
# learner calls (learner/learner_state.h), with the network, optimiser and replay code they fill.
set(WINGMAN_FUZZ_LEARNER ${PROJECT_SOURCE_DIR}/learner)
wingman_add_fuzzer(checkpoint
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_fuzz.cpp ${WINGMAN_FUZZ_LEARNER}/learner_state.cpp
          ${WINGMAN_FUZZ_LEARNER}/replay.cpp ${WINGMAN_FUZZ_LEARNER}/q_learning.cpp
          ${WINGMAN_FUZZ_LEARNER}/dqn.cpp ${WINGMAN_FUZZ_LEARNER}/double_dqn.cpp
          ${WINGMAN_FUZZ_LEARNER}/nn/layers.cpp ${WINGMAN_FUZZ_LEARNER}/nn/loss.cpp
          ${WINGMAN_FUZZ_LEARNER}/nn/optimizer.cpp ${WINGMAN_FUZZ_LEARNER}/nn/init.cpp
          ${WINGMAN_FUZZ_LEARNER}/nn/network.cpp ${WINGMAN_FUZZ_LEARNER}/nn/checkpoint.cpp
          ${WINGMAN_FUZZ_LEARNER}/nn/actor_critic.cpp ${WINGMAN_FUZZ_LEARNER}/nn/lstm.cpp
          ${PROJECT_SOURCE_DIR}/common/run_dir.cpp ${PROJECT_SOURCE_DIR}/common/tensorboard.cpp
          ${PROJECT_SOURCE_DIR}/common/metrics_record.cpp
  LIBS -lspdlog -lfmt
  TARGETS wingman_common Eigen3::Eigen)
