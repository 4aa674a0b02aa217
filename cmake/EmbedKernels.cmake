# Embeds OpenCL sources into a binary as a generated table {name, text} returned by the
# C++ function dtvr::FUNCTION(), so the installed tools need no kernel files:
#   dtvr_embed_kernels(OUT FUNCTION files...)
# The renderer's table (kernels/*.cl and the headers they include) is
# embedded_kernel_files(); DTVR_KERNEL_DIR at run time overrides it to iterate on
# kernels without rebuilding. The benchmarks embed their own kernels (bench/kernels) as a
# second table (host/cl/kernel_source.h add_kernel_files).
function(dtvr_embed_kernels OUT FUNCTION)
  dtvr_embed_files(${OUT} ${FUNCTION} host/cl/kernel_source.h KernelFile ${ARGN})
endfunction()

# The same for any files: dtvr_embed_files(OUT FUNCTION HEADER TYPE files...) defines
# const std::vector<TYPE>& dtvr::FUNCTION(), TYPE being a {name, text} struct of HEADER
# (the viewer's page, host/view/page, is embedded this way).
function(dtvr_embed_files OUT FUNCTION HEADER TYPE)
  string(REPLACE ";" "|" files "${ARGN}")  # a list would split into several arguments
  set(script ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/EmbedKernelsScript.cmake)
  add_custom_command(
    OUTPUT ${OUT}
    COMMAND ${CMAKE_COMMAND} -DOUT=${OUT} -DFUNCTION=${FUNCTION} -DHEADER=${HEADER} -DTYPE=${TYPE}
            -DFILES=${files} -P ${script}
    DEPENDS ${ARGN} ${script}
    COMMENT "Embedding files (${FUNCTION})"
    VERBATIM)
endfunction()
