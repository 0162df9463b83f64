cmake_minimum_required(VERSION 3.25)
project(parapick VERSION 0.1.0 DESCRIPTION "Eye-in-hand parallelogram pick-and-place daemon" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PARAPICK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARAPICK_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(PARAPICK_WERROR "Treat compiler warnings as errors" OFF)
set(PARAPICK_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined (empty: none)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/ParapickTargets.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio OPTIONAL_COMPONENTS aruco)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(lib)
add_subdirectory(drivers)
add_subdirectory(app)

if(PARAPICK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PARAPICK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
