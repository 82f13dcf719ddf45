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

# rl suites: every tests/rl_*_test.cc is one test executable, linked with the room of rl/ it
# tests (rl/CMakeLists.txt) and so with the rooms below it only
set(UMV_RL_TEST_ROOM_rl_ppo_test core)
set(UMV_RL_TEST_ROOM_rl_guideline_test tasks)
set(UMV_RL_TEST_ROOM_rl_wasabi_test tasks)
set(UMV_RL_TEST_ROOM_rl_policy_test tools)
set(UMV_RL_TEST_ROOM_rl_recording_test tools)
file(GLOB UMV_RL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rl_*_test.cc)
foreach(src IN LISTS UMV_RL_TESTS)
  get_filename_component(name ${src} NAME_WE)
  set(room training)  # the runner reads the configuration files most suites use
  if(DEFINED UMV_RL_TEST_ROOM_${name})
    set(room ${UMV_RL_TEST_ROOM_${name}})
  endif()
  umv_add_test(${name} SOURCES ${src} LIBS umv_rl_${room})
  add_dependencies(${name} umv)
endforeach()
if(UMV_BUILD_BENCHMARKS)
  add_test(NAME bench_env_runs COMMAND bench_env --benchmark_min_time=0.01)
  set_tests_properties(bench_env_runs PROPERTIES LABELS smoke TIMEOUT 120)
endif()

# trajectory optimization (IPOPT): derivatives, invariants, a solve, the command
umv_add_test(trajopt_test SOURCES trajopt_test.cc LIBS umv_trajopt)
add_dependencies(trajopt_test umv)

# data-parallel PPO over MPI: 2 ranks (oversubscribed on a small machine) against one process
if(TARGET MPI::MPI_CXX AND MPIEXEC_EXECUTABLE)
  add_executable(mpi_ppo_test mpi_ppo_test.cc)
  target_link_libraries(mpi_ppo_test PRIVATE umv_rl_core GTest::gtest)
  umv_set_warnings(mpi_ppo_test)
  add_test(NAME mpi_ppo_test COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe --allow-run-as-root -np 2
                                     $<TARGET_FILE:mpi_ppo_test> --gtest_color=no)
  set_tests_properties(mpi_ppo_test PROPERTIES LABELS unit TIMEOUT 120)
  # mpirun -np 2 umv train: one log, a killed rank ends the job, resume single and over MPI
  add_test(NAME umv_mpi_train COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/mpi_train_test.sh
                                      $<TARGET_FILE:umv> ${MPIEXEC_EXECUTABLE}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(umv_mpi_train PROPERTIES LABELS unit TIMEOUT 300)
endif()

# learning on the real task: about a minute, labelled slow (skip locally with -LE slow)
umv_add_test(learning_test SOURCES learning_test.cc LIBS umv_rl_training LABELS slow TIMEOUT 900)
if(UMV_BUILD_BENCHMARKS)
  add_test(NAME bench_eval_runs COMMAND bench_eval --benchmark_min_time=0.01)
  set_tests_properties(bench_eval_runs PROPERTIES LABELS smoke TIMEOUT 120)
  add_test(NAME bench_train_runs COMMAND bench_train)
  set_tests_properties(bench_train_runs PROPERTIES LABELS smoke TIMEOUT 300)
endif()

# DDS service suites: every tests/service_*_test.cc; they spawn `umv serve` and talk to it
# over real DDS (loopback UDP, a domain per test)
file(GLOB UMV_SERVICE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/service_*_test.cc)
foreach(src IN LISTS UMV_SERVICE_TESTS)
  get_filename_component(name ${src} NAME_WE)
  umv_add_test(${name} SOURCES ${src} LIBS umv_service TIMEOUT 240)
  add_dependencies(${name} umv)
endforeach()

# umv drive in a pseudo-terminal against umv serve: keys change the command, a key triggers
# the stunt, the status line shows its result
add_test(NAME umv_drive_pty COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/drive_pty_test.py
                                    $<TARGET_FILE:umv>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(umv_drive_pty PROPERTIES LABELS unit TIMEOUT 90)

# umv report end to end: real policies, JSON/CSV numbers, the page and each figure rendered
# in headless Chromium and checked not blank
# (Debian's interpreter, which has python3-numpy, before any other python3 on the PATH)
if(EXISTS /usr/bin/python3)
  set(UMV_DEBIAN_PYTHON /usr/bin/python3)
else()
  set(UMV_DEBIAN_PYTHON python3)
endif()
add_test(NAME umv_report COMMAND ${UMV_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/report_test.py
                                 $<TARGET_FILE:umv>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(umv_report PROPERTIES LABELS unit TIMEOUT 300)

# umv eval --record and umv replay end to end: the page in headless Chromium with the network
# off (drawn, the robot moves with the slider, no script error), SVG views, broken recordings
add_test(NAME umv_replay COMMAND ${UMV_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/replay_test.py
                                 $<TARGET_FILE:umv>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(umv_replay PROPERTIES LABELS unit TIMEOUT 300)

# interoperability with another DDS implementation: a Cyclone DDS client (C, types from
# idl/linerides.idl by Cyclone's idlc) reads states from umv serve and triggers a stunt
find_package(CycloneDDS QUIET)
if(CycloneDDS_FOUND)
  enable_language(C)
  idlc_generate(TARGET linerides_cyclone_idl FILES ${PROJECT_SOURCE_DIR}/idl/linerides.idl)
  add_executable(cyclone_client interop/cyclone_client.c)
  target_link_libraries(cyclone_client PRIVATE linerides_cyclone_idl CycloneDDS::ddsc)
  add_test(NAME service_interop_cyclone
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interop/cyclone_interop.sh $<TARGET_FILE:umv>
                   $<TARGET_FILE:cyclone_client>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(service_interop_cyclone PROPERTIES LABELS unit TIMEOUT 90)
else()
  message(STATUS "Cyclone DDS not found: the DDS interoperability test is left out "
                 "(scripts/setup.sh installs cyclonedds-dev)")
endif()
