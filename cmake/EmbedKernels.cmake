# Embeds the OpenCL sources (kernels/*.cl and the shared headers they include) into the
# binary as a generated table {name, text}, so the installed tool needs no kernel files.
# DTVR_KERNEL_DIR at run time overrides the table to iterate on kernels without rebuilding.
function(dtvr_embed_kernels OUT)
  string(REPLACE ";" "|" files "${ARGN}")  # a list would split into several arguments
  add_custom_command(
    OUTPUT ${OUT}
    COMMAND ${CMAKE_COMMAND} -DOUT=${OUT} -DFILES=${files} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernelsScript.cmake
    DEPENDS ${ARGN} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernelsScript.cmake
    COMMENT "Embedding OpenCL kernels"
    VERBATIM)
endfunction()
