cmake_minimum_required(VERSION 3.20)
project(shoal VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

option(SHOAL_ENABLE_TESTS "Build the GoogleTest suite" ON)
option(SHOAL_ENABLE_BENCHMARKS "Build the benchmarks in perf/" ON)
option(SHOAL_ENABLE_MPI "Build `shoal sweep` with MPI where an MPI is found" ON)
option(SHOAL_ENABLE_FUZZERS "Build the libFuzzer targets of the readers in fuzz/ (clang; the sanitize preset)" OFF)
option(SHOAL_NATIVE "Compile for the building machine's CPU (-march=native)" OFF)
set(SHOAL_REQUIRE_BACKENDS "OpenMP;Serial" CACHE STRING
    "Kokkos backends that the Kokkos found must have (configure fails otherwise)")

# Kokkos wants these before find_package(Kokkos).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Debian's ccache, where installed (scripts/setup.sh installs it), keeps CI's several builds
# cheap. Paths below the source folder are hashed relative to it, so clones share the cache.
# Under nvcc_wrapper too: ccache takes it for nvcc (by its name), and its preprocessed mode sees
# the device code's branches (a change under __CUDA_ARCH__ alone is a miss). nvcc_wrapper is a
# script that a CUDA update leaves as it was, so the compiler ccache checks is nvcc's release and
# the host compiler's version, not the script's date.
find_program(SHOAL_CCACHE ccache)
if(SHOAL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(shoal_ccache_env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR})
  if(CMAKE_CXX_COMPILER MATCHES "nvcc_wrapper")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} --version OUTPUT_VARIABLE shoal_nvcc_version)
    string(REGEX MATCH "V[0-9][0-9.]*" shoal_nvcc_version "${shoal_nvcc_version}")
    list(APPEND shoal_ccache_env
         "CCACHE_COMPILERCHECK=string:nvcc-${shoal_nvcc_version}-host-${CMAKE_CXX_COMPILER_VERSION}")
  endif()
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env ${shoal_ccache_env} ${SHOAL_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(ShoalDependencies)

add_subdirectory(python)
add_subdirectory(src)
include(ShoalPackage)
if(SHOAL_ENABLE_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
if(SHOAL_ENABLE_BENCHMARKS)
  add_subdirectory(perf)
endif()
if(SHOAL_ENABLE_FUZZERS)
  add_subdirectory(fuzz)
endif()
add_subdirectory(docs)  # the site: the target docs and, with the tests, the docs label
