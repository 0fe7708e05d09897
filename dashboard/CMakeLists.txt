# wingman_dashboard: the live training dashboard. Its core (run model, hub, run-folder tail, HTTP
# server with server-sent events, /metrics) is DDS-free and fed by plain messages; the passive DDS
# subscriber is the *_dds.* edge (wingman_dashboard_dds), built when wingman_dds exists.
# dashboard_run.cpp is `wingman dashboard`'s job; it reads a run's map with the planner.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is the split (compiled) build; its pkg-config file carries the defines the
# library was compiled with, which the header must see too.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

set(WEB_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/web/app.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/charts.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/world.js
  ${CMAKE_CURRENT_SOURCE_DIR}/web/style.css)
set(WEB_CPP ${CMAKE_BINARY_DIR}/generated/dashboard/web_assets.cpp)
add_custom_command(
  OUTPUT ${WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${WEB_CPP} "-DFILES=${WEB_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the dashboard page"
  VERBATIM)

add_library(wingman_dashboard STATIC
  run_model.cpp hub.cpp sse.cpp prometheus.cpp run_folder.cpp recorder.cpp server.cpp world.cpp
  dashboard_run.cpp ${WEB_CPP})
target_link_libraries(wingman_dashboard PUBLIC wingman_common PRIVATE PkgConfig::HTTPLIB wingman_planner)
# Where the page's sources live, for `--set dashboard.web_dir=...` during development.
target_compile_definitions(wingman_dashboard PUBLIC
  WINGMAN_DASHBOARD_WEB_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/web")

# The passive DDS subscriber: only this file includes Fast DDS; it reuses the transport's
# participant (XML profiles) and IDL conversion. Reader QoS: dashboard_qos.xml (BEST_EFFORT).
if(TARGET wingman_dds)
  add_library(wingman_dashboard_dds STATIC dashboard_dds.cpp)
  target_link_libraries(wingman_dashboard_dds PUBLIC wingman_dashboard wingman_dds)
  target_compile_definitions(wingman_dashboard_dds PRIVATE
    WINGMAN_DASHBOARD_QOS_FILE="${CMAKE_CURRENT_SOURCE_DIR}/dashboard_qos.xml")
  target_compile_definitions(wingman_dashboard_dds PUBLIC WINGMAN_HAVE_DASHBOARD_DDS=1)
endif()
