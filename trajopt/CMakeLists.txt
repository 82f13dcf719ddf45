# trajopt: guidelines by trajectory optimization (the backflip's two-mass model) with IPOPT
# (Debian's coinor-libipopt-dev). Knows nothing of the UMV simulation or of RL.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(umv_trajopt STATIC src/backflip.cc)
target_include_directories(umv_trajopt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(umv_trajopt PUBLIC umv_common Eigen3::Eigen PRIVATE PkgConfig::IPOPT)
umv_set_warnings(umv_trajopt)
