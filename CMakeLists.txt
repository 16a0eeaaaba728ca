cmake_minimum_required(VERSION 3.25)
project(grainline VERSION 0.1.0
        DESCRIPTION "Header-only DEM for granular packings and their contact networks"
        LANGUAGES CXX)

# Options default to ON only when grainline is the top-level project, so that a
# parent project that adds us with add_subdirectory() builds nothing it did not ask for.
option(GRAINLINE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(GRAINLINE_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(GRAINLINE_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
# Instruction set for our own tests, examples and benchmarks (consumers choose their own
# flags): empty = the compiler's default (x86-64: SSE2, 2 doubles per SIMD lane);
# x86-64-v3 = AVX2, 4 lanes, any x86 CPU since about 2015; native = this machine.
set(GRAINLINE_ARCH "" CACHE STRING "-march= for tests, examples and benchmarks (e.g. x86-64-v3, native; empty: compiler default)")

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Physics runs are hopeless unoptimised: Release is the default for everything here.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP COMPONENTS CXX)

# GNUInstallDirs before the target: its INSTALL_INTERFACE include dir reads
# CMAKE_INSTALL_INCLUDEDIR, which is empty until this is included.
include(GNUInstallDirs)

add_library(grainline INTERFACE)
add_library(grainline::grainline ALIAS grainline)
target_compile_features(grainline INTERFACE cxx_std_20)
target_include_directories(grainline INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(grainline INTERFACE Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
if(OpenMP_CXX_FOUND)
  # Optional: threads inside one run. Without OpenMP everything still works, serially.
  target_link_libraries(grainline INTERFACE OpenMP::OpenMP_CXX)
endif()

# Warnings for our own targets (not imposed on consumers).
add_library(grainline_warnings INTERFACE)
target_compile_options(grainline_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(GRAINLINE_ARCH)
  # No fused multiply-add: with FMA contraction the scalar (wall) and SIMD (pair) paths of
  # the one contact kernel would round differently, and the results would depend on the
  # instruction set. Without it, every -march gives the same bits as the default build.
  target_compile_options(grainline_warnings INTERFACE -march=${GRAINLINE_ARCH} -ffp-contract=off)
endif()

include(CMakePackageConfigHelpers)
install(TARGETS grainline EXPORT grainlineTargets)
install(DIRECTORY include/grainline DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT grainlineTargets NAMESPACE grainline::
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/grainline)
set(GRAINLINE_USES_OPENMP ${OpenMP_CXX_FOUND})
configure_package_config_file(cmake/grainlineConfig.cmake.in
  ${PROJECT_BINARY_DIR}/grainlineConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/grainline)
# Header-only: the version file must not pin an architecture.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/grainlineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/grainlineConfig.cmake
              ${PROJECT_BINARY_DIR}/grainlineConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/grainline)

if(GRAINLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINLINE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(GRAINLINE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
