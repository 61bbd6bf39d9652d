find_package(GTest REQUIRED)

# Tests that read ../shared/data: KEYRIG_DATA_DIR overrides the default location. In CI the
# folder is present, so those tests fail (not skip) when it is missing.
set(KEYRIG_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Third-party test data")

add_executable(keyrig_tests
  math/conventions_test.cpp
)
target_link_libraries(keyrig_tests PRIVATE keyrig_core keyrig_io GTest::gtest GTest::gtest_main keyrig_warnings)
target_compile_definitions(keyrig_tests PRIVATE
  KEYRIG_DATA_DIR_DEFAULT="${KEYRIG_DATA_DIR}"
  KEYRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  KEYRIG_BINARY_DIR="${PROJECT_BINARY_DIR}")
include(GoogleTest)
gtest_discover_tests(keyrig_tests DISCOVERY_TIMEOUT 60)
