cmake_minimum_required(VERSION 3.22)
project(routepref VERSION 0.1.0 LANGUAGES CXX)

# Targets only: every flag below is attached to a target, never set globally.
option(ROUTEPREF_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ROUTEPREF_BUILD_BENCH "Build the benchmarks in bench/" ON)
# The libFuzzer targets in fuzz/ (clang only; the `fuzz` preset): every target of ours is then
# built with -fsanitize=fuzzer-no-link,address,undefined.
option(ROUTEPREF_FUZZ "Build the fuzz targets in fuzz/ (clang)" OFF)

find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_path(LBFGSPP_INCLUDE_DIR LBFGSB.h REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PROJ CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)  # routepref-mpi only
find_path(OSMIUM_INCLUDE_DIR osmium/osm.hpp REQUIRED)  # libosmium ships no CMake config
# METIS (nested-dissection orderings of the LU in maxent/path_sums.cpp) ships no CMake config
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
# GLPK (the linear programmes of baselines/lp.cpp) ships no CMake config either
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
find_package(EXPAT REQUIRED)
find_package(BZip2 REQUIRED)
find_package(SUMO CONFIG QUIET)  # /usr/share/sumo/cmake/SUMOConfig.cmake
if(TARGET SUMO::libsumocpp)
  set(LIBSUMO_TARGET SUMO::libsumocpp)
else()
  find_path(LIBSUMO_INCLUDE_DIR libsumo/libsumo.h REQUIRED)
  find_library(LIBSUMO_LIBRARY NAMES sumocpp REQUIRED)
  add_library(libsumo_manual SHARED IMPORTED)
  set_target_properties(libsumo_manual PROPERTIES IMPORTED_LOCATION "${LIBSUMO_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${LIBSUMO_INCLUDE_DIR}")
  set(LIBSUMO_TARGET libsumo_manual)
endif()

# Shared warning and language settings, attached to each of our targets.
add_library(routepref_options INTERFACE)
target_compile_features(routepref_options INTERFACE cxx_std_20)
target_compile_options(routepref_options INTERFACE -Wall -Wextra -Wpedantic)
target_include_directories(routepref_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
if(ROUTEPREF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ROUTEPREF_FUZZ needs clang++ (libFuzzer): use the fuzz preset")
  endif()
  # UBSan's checks stay recoverable so that fuzz/ubsan.supp can silence a known upstream
  # report; scripts/fuzz.sh halts on every other one (UBSAN_OPTIONS=halt_on_error=1).
  target_compile_options(routepref_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fsanitize-recover=undefined
    -fno-omit-frame-pointer)
  target_link_options(routepref_options INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(graph)
add_subdirectory(importers)
add_subdirectory(matching)
add_subdirectory(maxent)
add_subdirectory(baselines)
add_subdirectory(mpi)
add_subdirectory(predict)
add_subdirectory(plot)
add_subdirectory(store)
add_subdirectory(pipeline)
add_subdirectory(serve)
add_subdirectory(sim)
add_subdirectory(tools)

if(ROUTEPREF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROUTEPREF_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ROUTEPREF_FUZZ)
  add_subdirectory(fuzz)
endif()
