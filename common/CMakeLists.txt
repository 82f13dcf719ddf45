# common: strict YAML field tables, atomic file writes, memory limits, output checks. Below every other module.
add_library(umv_common STATIC src/fields.cc src/memory.cc src/output.cc)
target_include_directories(umv_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(umv_common PRIVATE yaml-cpp)
umv_set_warnings(umv_common)
