add_executable(umv main.cc)
target_link_libraries(umv PRIVATE umv_rl umv_model CLI11::CLI11 spdlog::spdlog fmt::fmt)
umv_set_warnings(umv)
