file(GLOB UMV_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(umv ${UMV_CLI_SOURCES})
target_link_libraries(umv PRIVATE umv_service umv_rl_tools umv_trajopt umv_model CLI11::CLI11 spdlog::spdlog fmt::fmt)
umv_set_warnings(umv)
