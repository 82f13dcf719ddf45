# common: strict YAML field tables and atomic file writes. Below every other module.
add_library(umv_common STATIC src/fields.cc)
target_include_directories(umv_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(umv_common PRIVATE yaml-cpp)
umv_set_warnings(umv_common)
