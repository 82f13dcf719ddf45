umv_add_test(engine_test SOURCES engine_test.cc LIBS umv_engine)
umv_add_test(umv_model_test SOURCES umv_model_test.cc LIBS umv_model)
umv_add_test(params_test SOURCES params_test.cc LIBS umv_model)
add_dependencies(params_test umv)  # runs the umv binary

# the README's main job at this stage: the demo must run and exit 0
add_test(NAME umv_sim_demo COMMAND umv sim --seconds 2)
set_tests_properties(umv_sim_demo PROPERTIES LABELS smoke TIMEOUT 120)

# the benchmark program runs (its figures are read by hand, never asserted)
if(UMV_BUILD_BENCHMARKS)
  add_test(NAME bench_physics_runs
           COMMAND bench_physics --benchmark_min_time=0.01 --benchmark_repetitions=1)
  set_tests_properties(bench_physics_runs PROPERTIES LABELS smoke TIMEOUT 120)
endif()
