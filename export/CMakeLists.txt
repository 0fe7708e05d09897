# wingman_export: a Q-network or actor-critic checkpoint as an ONNX model (hand-encoded protobuf,
# export/onnx_writer.h) or as a PyTorch module file with its weights. No DDS, no protobuf library.
add_library(wingman_export STATIC onnx_writer.cpp policy_export.cpp)
target_link_libraries(wingman_export PUBLIC wingman_learner wingman_common)
target_include_directories(wingman_export PUBLIC ${PROJECT_SOURCE_DIR})
