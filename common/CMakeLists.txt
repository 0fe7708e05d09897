# wingman_common: configuration, run folders, logging, metrics records (JSONL, TensorBoard, CSV).
# No DDS.
add_library(wingman_common STATIC config.cpp run_dir.cpp metrics_record.cpp tensorboard.cpp
                                  metrics_csv.cpp run_record.cpp)
target_include_directories(wingman_common PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(wingman_common PUBLIC yaml-cpp nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
