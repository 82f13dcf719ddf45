# rl: guidelines, tasks, vectorized environments (later PPO, evaluation). Knows nothing of DDS.
file(GLOB UMV_RL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
                                           ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cc)
# umv replay's page: three.js (npm, pinned in web/package-lock.json; scripts/setup.sh runs
# npm ci) and the page template, embedded at build time so that the page needs no network
set(UMV_THREE_JS ${PROJECT_SOURCE_DIR}/web/node_modules/three/build/three.module.min.js)
if(NOT EXISTS ${UMV_THREE_JS})
  message(FATAL_ERROR "three.js is missing (${UMV_THREE_JS}): run scripts/setup.sh, or "
                      "'npm ci --prefix web' in the source folder")
endif()
add_executable(umv_embed ${PROJECT_SOURCE_DIR}/cmake/embed.cc)
set(UMV_REPLAY_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/replay_assets.cc)
add_custom_command(
  OUTPUT ${UMV_REPLAY_ASSETS}
  COMMAND umv_embed ${UMV_REPLAY_ASSETS} rl::assets kThreeJs=${UMV_THREE_JS}
          kReplayPage=${PROJECT_SOURCE_DIR}/web/replay.html
  DEPENDS umv_embed ${UMV_THREE_JS} ${PROJECT_SOURCE_DIR}/web/replay.html
  COMMENT "Embedding three.js and the replay page")
add_library(umv_rl STATIC ${UMV_RL_SOURCES} ${UMV_REPLAY_ASSETS})
target_include_directories(umv_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
target_link_libraries(umv_rl PUBLIC umv_model umv_common Eigen3::Eigen Threads::Threads
                             PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
umv_set_warnings(umv_rl)

# data-parallel training over MPI (rl/distributed.h), when the top level found it
if(MPI_CXX_FOUND)
  target_link_libraries(umv_rl PUBLIC MPI::MPI_CXX)
  target_compile_definitions(umv_rl PRIVATE UMV_HAVE_MPI=1)
  message(STATUS "MPI found: mpirun -np K umv train ... trains data-parallel")
else()
  message(STATUS "MPI not used: training and evaluation run single-process")
endif()

# ONNX export (rl/src/onnx_export.cc): Debian's libonnx-dev ships a CMake config whose
# onnx_proto target links protobuf::libprotobuf (from CMake's FindProtobuf) and sets
# ONNX_ML=1 and ONNX_NAMESPACE=onnx (it ships onnx-ml.pb.h only); onnx adds the checker
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED CONFIG)
target_link_libraries(umv_rl PRIVATE onnx onnx_proto protobuf::libprotobuf)
