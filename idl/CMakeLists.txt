# DDS type support generated from idl/*.idl by fastddsgen at build time.
file(GLOB WINGMAN_IDL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.idl)
set(WINGMAN_IDL_OUT ${CMAKE_BINARY_DIR}/generated/idl)
wingman_generate_idl(WINGMAN_IDL_SRCS ${WINGMAN_IDL_OUT} ${WINGMAN_IDL_FILES})
add_library(wingman_idl STATIC ${WINGMAN_IDL_SRCS})
target_include_directories(wingman_idl PUBLIC ${WINGMAN_IDL_OUT})
target_link_libraries(wingman_idl PUBLIC fastrtps fastcdr)
# Generated code is not ours to lint.
target_compile_options(wingman_idl PRIVATE -w)
set_target_properties(wingman_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
