find_package(GTest REQUIRED)

# Tests that read ../shared/data: the KEYRIG_DATA_DIR environment variable overrides this
# default at run time. In CI the folder is present, so those tests fail (never skip) when it
# is missing.
set(KEYRIG_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Third-party test data")

# tests/ mirrors src/; every *_test.cpp below is part of the one test binary.
file(GLOB_RECURSE KEYRIG_TEST_SOURCES CONFIGURE_DEPENDS *_test.cpp support/*.cpp)
add_executable(keyrig_tests ${KEYRIG_TEST_SOURCES})
target_include_directories(keyrig_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(keyrig_tests PRIVATE keyrig_core keyrig_io keyrig_pipeline
  nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main keyrig_warnings)
if(TARGET keyrig_demo)
  target_link_libraries(keyrig_tests PRIVATE keyrig_demo)
endif()
if(TARGET keyrig_render)
  target_link_libraries(keyrig_tests PRIVATE keyrig_render)
endif()
target_compile_definitions(keyrig_tests PRIVATE
  KEYRIG_DATA_DIR_DEFAULT="${KEYRIG_DATA_DIR}"
  KEYRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KEYRIG_BINARY_DIR="${PROJECT_BINARY_DIR}"
  KEYRIG_CLI_PATH="$<$<TARGET_EXISTS:keyrig>:$<TARGET_FILE:keyrig>>")
if(TARGET keyrig)
  add_dependencies(keyrig_tests keyrig)
endif()
include(GoogleTest)
gtest_discover_tests(keyrig_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
