# doa_embed_files(TARGET lib OUTPUT name.cc FUNCTION Namespace::Function FILES a.json b.html ...)
# compiles the files' bytes into `lib` as a table the code looks up by file name:
#   std::span<const doa::EmbeddedFile> Namespace::Function();
# (common/embedded_file.h). Changing a file regenerates the table.
set(DOA_EMBED_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/DoaEmbedScript.cmake CACHE INTERNAL "")

function(doa_embed_files)
  cmake_parse_arguments(ARG "" "TARGET;OUTPUT;FUNCTION" "FILES" ${ARGN})
  set(output ${CMAKE_CURRENT_BINARY_DIR}/${ARG_OUTPUT})
  set(absolute)
  foreach(file IN LISTS ARG_FILES)
    get_filename_component(path ${file} ABSOLUTE)
    list(APPEND absolute ${path})
  endforeach()
  string(REPLACE ";" "|" joined "${absolute}")
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} -DFUNCTION=${ARG_FUNCTION} "-DFILES=${joined}"
            -P ${DOA_EMBED_SCRIPT}
    DEPENDS ${absolute} ${DOA_EMBED_SCRIPT}
    COMMENT "Embedding ${ARG_OUTPUT}" VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE ${output})
endfunction()
