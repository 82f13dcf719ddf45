# The DDS types: fastddsgen (Debian's 2.3.0) writes C++ from idl/*.idl into the build tree at
# build time; nothing generated is committed. fastddsgen refuses an output directory that
# does not exist, so the command creates it first.
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(UMV_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(UMV_IDL_FILES linerides)
set(UMV_IDL_SOURCES)
foreach(name IN LISTS UMV_IDL_FILES)
  set(idl ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
  set(outputs ${UMV_IDL_OUT}/${name}.h ${UMV_IDL_OUT}/${name}.cxx
              ${UMV_IDL_OUT}/${name}PubSubTypes.h ${UMV_IDL_OUT}/${name}PubSubTypes.cxx)
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${UMV_IDL_OUT}
    COMMAND ${FASTDDSGEN} -replace -d ${UMV_IDL_OUT} ${idl}
    DEPENDS ${idl}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND UMV_IDL_SOURCES ${outputs})
endforeach()

# generated code: compiled without the project's warning flags (and never with -Werror)
add_library(umv_idl STATIC ${UMV_IDL_SOURCES})
target_include_directories(umv_idl SYSTEM PUBLIC ${UMV_IDL_OUT})
target_link_libraries(umv_idl PUBLIC fastrtps fastcdr)
set_target_properties(umv_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
