# benchmarks: physics cost of the UMV on ODE against the same robot on MuJoCo.
# (Debian's mujoco config names /usr/include/libqhull_r/, which libqhull-dev provides.)
find_package(mujoco REQUIRED)

add_executable(bench_physics bench_physics.cc umv_mjcf.cc)
target_link_libraries(bench_physics PRIVATE umv_model benchmark::benchmark mujoco::mujoco)
umv_set_warnings(bench_physics)

add_executable(bench_env bench_env.cc)
target_link_libraries(bench_env PRIVATE umv_rl_tasks benchmark::benchmark)
target_compile_definitions(bench_env PRIVATE UMV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
umv_set_warnings(bench_env)

add_executable(bench_train bench_train.cc)
target_link_libraries(bench_train PRIVATE umv_rl_training benchmark::benchmark)
target_compile_definitions(bench_train PRIVATE UMV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
umv_set_warnings(bench_train)

add_executable(bench_eval bench_eval.cc)
target_link_libraries(bench_eval PRIVATE umv_rl_training benchmark::benchmark)
target_compile_definitions(bench_eval PRIVATE UMV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
umv_set_warnings(bench_eval)

# the DDS service end to end: command-to-state latency and state throughput (a program, not
# Google Benchmark: it starts umv serve in its own process)
add_executable(bench_dds bench_dds.cc)
target_link_libraries(bench_dds PRIVATE umv_service fmt::fmt)
target_compile_definitions(bench_dds PRIVATE UMV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             UMV_BINARY_PATH="$<TARGET_FILE:umv>")
add_dependencies(bench_dds umv)
umv_set_warnings(bench_dds)
