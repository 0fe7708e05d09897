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
)
target_link_libraries(wingman_report PUBLIC wingman_common wingman_planner wingman_worker wingman_learner
  nlohmann_json::nlohmann_json yaml-cpp)
# gnuplot (Debian gnuplot-nox) draws the figures as SVG; its path is baked in when found.
target_compile_definitions(wingman_report PRIVATE WINGMAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_program(WINGMAN_GNUPLOT gnuplot)
if(WINGMAN_GNUPLOT)
  target_compile_definitions(wingman_report PRIVATE WINGMAN_GNUPLOT="${WINGMAN_GNUPLOT}")
endif()
