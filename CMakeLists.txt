cmake_minimum_required(VERSION 3.25)
project(LineRidesCPU VERSION 0.1.0 LANGUAGES CXX)

# ---- global build settings ---------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(UMV_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (on in CI)" OFF)
option(UMV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(UMV_BUILD_BENCHMARKS "Build the benchmark programs" ON)
# AVX2 and FMA (x86-64-v3) make the float32 networks several times faster. It must apply to
# every target alike: Eigen aligns its vectorizable members (a Quaterniond inside UmvSim)
# by the instruction set, so mixing flags changes struct layouts between libraries. Not
# -march=native: its AVX-512 makes valgrind die with SIGILL (NOTES.md).
option(UMV_X86_64_V3 "Build for x86-64-v3 (AVX2, FMA)" ON)
if(UMV_X86_64_V3 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_options(-march=x86-64-v3)
endif()

# Warnings for the project's own targets only (added per target by umv_set_warnings).
function(umv_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(UMV_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# ---- dependencies (Debian packages, installed by scripts/setup.sh) --------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)

# ---- modules, in the direction of DESIGN.md's arrows -------------------------------------
add_subdirectory(common)      # YAML field tables, atomic writes: below everything
add_subdirectory(engine)      # ODE, knows nothing of the UMV
add_subdirectory(umv_model)   # the robot, on engine
add_subdirectory(rl)          # guidelines, tasks, envs: on umv_model
add_subdirectory(cli)         # the umv executable

if(UMV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(cmake/UmvTest.cmake)
  add_subdirectory(tests)
endif()

if(UMV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
