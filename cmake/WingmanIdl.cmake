# wingman_generate_idl(OUT_SRCS OUT_DIR idl...)
# Runs fastddsgen at build time on each IDL file; the generated C++ lands in the build tree only.
function(wingman_generate_idl out_srcs out_dir)
  set(srcs)
  foreach(idl ${ARGN})
    get_filename_component(name ${idl} NAME_WE)
    get_filename_component(abs ${idl} ABSOLUTE)
    set(gen ${out_dir}/${name}.cxx ${out_dir}/${name}.h
            ${out_dir}/${name}PubSubTypes.cxx ${out_dir}/${name}PubSubTypes.h)
    add_custom_command(
      OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND ${FASTDDSGEN} -replace -cs -d ${out_dir} ${abs}
      DEPENDS ${abs}
      COMMENT "fastddsgen ${name}.idl"
      VERBATIM)
    list(APPEND srcs ${gen})
  endforeach()
  set(${out_srcs} ${srcs} PARENT_SCOPE)
endfunction()
