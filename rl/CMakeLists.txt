# rl: guidelines, tasks, vectorized environments (later PPO, evaluation). Knows nothing of DDS.
file(GLOB UMV_RL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
                                           ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cc)
add_library(umv_rl STATIC ${UMV_RL_SOURCES})
target_include_directories(umv_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
target_link_libraries(umv_rl PUBLIC umv_model umv_common Eigen3::Eigen Threads::Threads
                             PRIVATE yaml-cpp nlohmann_json::nlohmann_json fmt::fmt)
umv_set_warnings(umv_rl)

# ONNX export (rl/src/onnx_export.cc): Debian's libonnx-dev ships a CMake config whose
# onnx_proto target links protobuf::libprotobuf (from CMake's FindProtobuf) and sets
# ONNX_ML=1 and ONNX_NAMESPACE=onnx (it ships onnx-ml.pb.h only); onnx adds the checker
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED CONFIG)
target_link_libraries(umv_rl PRIVATE onnx onnx_proto protobuf::libprotobuf)
