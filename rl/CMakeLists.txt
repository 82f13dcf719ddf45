# rl: guidelines, tasks, vectorized environments (later PPO, evaluation). Knows nothing of DDS.
file(GLOB UMV_RL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
                                           ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cc)
add_library(umv_rl STATIC ${UMV_RL_SOURCES})
target_include_directories(umv_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(umv_rl PUBLIC umv_model umv_common Eigen3::Eigen Threads::Threads
                             PRIVATE yaml-cpp)
umv_set_warnings(umv_rl)
