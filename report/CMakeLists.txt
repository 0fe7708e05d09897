# wingman_report: the evaluation sets with the report's extras (flown paths, path length against
# FM², separation, per place), reading run folders, statistics, figures (gnuplot SVG) and the
# self-contained HTML / Markdown report. No Fast DDS: it reads what the runs wrote.
add_library(wingman_report STATIC
  stats.cpp
  run_data.cpp
  evaluation.cpp
  tiers.cpp
  set_cache.cpp
  figures.cpp
  report.cpp
  report_render.cpp
  run_folders.cpp
  run_eval.cpp
  compare_jobs.cpp
  compare.cpp
  play.cpp
  eval_tables.cpp
  eval_command.cpp
  train_command.cpp
)
# The set cache's key holds a hash of the code that plans and checks a set (planner/, worker/,
# the set code of report/) and of the compiler and flags, regenerated when one of them changes.
file(GLOB WINGMAN_SET_CODE CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/planner/*.cpp ${PROJECT_SOURCE_DIR}/planner/*.h
  ${PROJECT_SOURCE_DIR}/worker/*.cpp ${PROJECT_SOURCE_DIR}/worker/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/tiers.cpp ${CMAKE_CURRENT_SOURCE_DIR}/tiers.h
  ${CMAKE_CURRENT_SOURCE_DIR}/set_cache.cpp ${CMAKE_CURRENT_SOURCE_DIR}/set_cache.h
  ${CMAKE_CURRENT_SOURCE_DIR}/evaluation.cpp ${CMAKE_CURRENT_SOURCE_DIR}/evaluation.h)
list(SORT WINGMAN_SET_CODE)
set(WINGMAN_SET_CODE_LINES "")
foreach(f IN LISTS WINGMAN_SET_CODE)
  string(APPEND WINGMAN_SET_CODE_LINES "${f}\n")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/set_code.txt CONTENT "${WINGMAN_SET_CODE_LINES}" @ONLY)
string(TOUPPER "${CMAKE_BUILD_TYPE}" WINGMAN_BUILD_TYPE_UPPER)
set(WINGMAN_SET_CODE_EXTRA "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${WINGMAN_BUILD_TYPE_UPPER}} Ceres ${Ceres_VERSION} Eigen ${Eigen3_VERSION}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/set_code_hash.h
  COMMAND ${CMAKE_COMMAND} -DLIST=${CMAKE_CURRENT_BINARY_DIR}/set_code.txt
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/set_code_hash.h -DROOT=${PROJECT_SOURCE_DIR}
          "-DEXTRA=${WINGMAN_SET_CODE_EXTRA}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/hash_sources.cmake
  DEPENDS ${WINGMAN_SET_CODE} ${CMAKE_CURRENT_SOURCE_DIR}/hash_sources.cmake
          ${CMAKE_CURRENT_BINARY_DIR}/set_code.txt
  COMMENT "Hashing the code that plans evaluation sets")
target_sources(wingman_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/set_code_hash.h)
target_include_directories(wingman_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(wingman_report PUBLIC wingman_common wingman_planner wingman_worker wingman_learner
  nlohmann_json::nlohmann_json yaml-cpp)
# gnuplot (Debian gnuplot-nox) draws the figures as SVG; its path is baked in when found.
target_compile_definitions(wingman_report PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  WINGMAN_PRESETS_DIR="${PROJECT_SOURCE_DIR}/deploy/presets")
find_program(WINGMAN_GNUPLOT gnuplot)
if(WINGMAN_GNUPLOT)
  target_compile_definitions(wingman_report PRIVATE WINGMAN_GNUPLOT="${WINGMAN_GNUPLOT}")
endif()
