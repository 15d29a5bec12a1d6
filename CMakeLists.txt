cmake_minimum_required(VERSION 3.25)
project(fftune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FFTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FFTUNE_BUILD_TESTS "Build the test suites" ON)
option(FFTUNE_BUILD_BENCH "Build the benchmarks" ON)
option(FFTUNE_FUZZ "Build the libFuzzer targets in fuzz/ (Clang; turns the sanitizers on)" OFF)

if(FFTUNE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FFTUNE_FUZZ needs Clang for libFuzzer, not ${CMAKE_CXX_COMPILER_ID}: configure a fresh build directory "
                      "with -DCMAKE_CXX_COMPILER=clang++ (Debian packages clang and libclang-rt-14-dev)")
endif()

include(cmake/warnings.cmake)
include(cmake/build_speed.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(FFTUNE_SANITIZE OR FFTUNE_FUZZ)
  # -O1 keeps the sanitized Debug build (with Eigen's bounds assertions) fast enough to run every test.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(SQLite3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs freetype)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(core)
add_subdirectory(storage)
add_subdirectory(web)
add_subdirectory(server)

if(FFTUNE_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  include(cmake/gtest_suites.cmake)
  add_subdirectory(tests)
endif()

if(FFTUNE_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(FFTUNE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
