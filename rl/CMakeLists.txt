# rl: reinforcement learning for the UMV, in five rooms along the data path. Each is its own
# library, and the arrows go one way (each room links only the rooms below it):
#   tools      -> training -> evaluation -> tasks -> core
#   core        env interface, vectorized env, networks, PPO, the policy file (no robot, no task)
#   tasks       guidelines, the robot interface and the UMV behind it, the LineRides task and
#               its stunt tracker, the WASABI-style baseline's reference and critic
#   evaluation  umv eval's protocol, the driving test, recordings
#   training    the runner: configuration files, the curriculum, checkpoints, logs
#   tools       the HTML report, the replay page (with the web assets), ONNX export
# Nothing here knows of DDS.
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

# umv_rl_room(NAME room [PUBLIC libs...] [PRIVATE libs...]): rl/ROOM/src/*.cc as umv_rl_ROOM
function(umv_rl_room room)
  cmake_parse_arguments(ARG "" "" "PUBLIC;PRIVATE;EXTRA_SOURCES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${room}/src/*.cc)
  add_library(umv_rl_${room} STATIC ${sources} ${ARG_EXTRA_SOURCES})
  target_include_directories(umv_rl_${room} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${room}/include)
  target_link_libraries(umv_rl_${room} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE})
  umv_set_warnings(umv_rl_${room})
endfunction()

umv_rl_room(core PUBLIC umv_common Eigen3::Eigen Threads::Threads)
# data-parallel training over MPI (rl/distributed.h), when the top level found it
if(MPI_CXX_FOUND)
  target_link_libraries(umv_rl_core PUBLIC MPI::MPI_CXX)
  target_compile_definitions(umv_rl_core PRIVATE UMV_HAVE_MPI=1)
  message(STATUS "MPI found: mpirun -np K umv train ... trains data-parallel")
else()
  message(STATUS "MPI not used: training and evaluation run single-process")
endif()

umv_rl_room(tasks PUBLIC umv_rl_core umv_model PRIVATE yaml-cpp)
umv_rl_room(evaluation PUBLIC umv_rl_tasks PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
umv_rl_room(training PUBLIC umv_rl_evaluation PRIVATE yaml-cpp nlohmann_json::nlohmann_json)

# umv replay's page: three.js (npm, pinned in web/package-lock.json; scripts/setup.sh runs
# npm ci) and the page template, embedded at build time so that the page needs no network;
# only the tools need them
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
# ONNX export (rl/tools/src/onnx_export.cc): Debian's libonnx-dev ships a CMake config whose
# onnx_proto target links protobuf::libprotobuf (from CMake's FindProtobuf) and sets
# ONNX_ML=1 and ONNX_NAMESPACE=onnx (it ships onnx-ml.pb.h only); onnx adds the checker
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED CONFIG)
umv_rl_room(tools EXTRA_SOURCES ${UMV_REPLAY_ASSETS} PUBLIC umv_rl_training
            PRIVATE nlohmann_json::nlohmann_json fmt::fmt onnx onnx_proto protobuf::libprotobuf)
