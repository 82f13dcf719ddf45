# engine: a thin RAII layer over ODE. Knows nothing of the UMV.
add_library(umv_engine STATIC src/world.cc src/world_joints.cc src/world_step.cc)
target_include_directories(umv_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(umv_engine PUBLIC Eigen3::Eigen PRIVATE PkgConfig::ODE)
umv_set_warnings(umv_engine)
