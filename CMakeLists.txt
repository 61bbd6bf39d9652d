cmake_minimum_required(VERSION 3.25)
project(keyrig VERSION 0.1.0 LANGUAGES CXX)

option(KEYRIG_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KEYRIG_BUILD_CLI "Build the keyrig command-line tool" ON)
option(KEYRIG_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(KEYRIG_WERROR "Treat warnings as errors" OFF)
option(KEYRIG_BUILD_RENDER "Build keyrig_render and `keyrig render` (needs OSMesa: libosmesa6-dev)" ON)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(CLI11 CONFIG QUIET)

include(cmake/warnings.cmake)

add_subdirectory(src)
if(KEYRIG_BUILD_CLI)
  add_subdirectory(tools/cli)
endif()
if(KEYRIG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(fuzz)
