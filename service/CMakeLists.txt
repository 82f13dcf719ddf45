# service: the DDS evaluation service and its clients (service/README.md), on rl and idl.
file(GLOB UMV_SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(umv_service STATIC ${UMV_SERVICE_SOURCES})
target_include_directories(umv_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(nlohmann_json REQUIRED)
target_link_libraries(umv_service PUBLIC umv_rl_training umv_idl fastrtps fastcdr nlohmann_json::nlohmann_json
                                  PRIVATE fmt::fmt)
umv_set_warnings(umv_service)
