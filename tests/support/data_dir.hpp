// Test helper: where the third-party test data (../shared/data) is. KEYRIG_DATA_DIR in the
// environment overrides the path configured at build time. Tests that need the data call
// require_data_file(), which FAILS (never skips) when the file is missing.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace keyrig::test {

inline std::string data_dir() {
  if (const char* env = std::getenv("KEYRIG_DATA_DIR"); env && *env) return env;
  return KEYRIG_DATA_DIR_DEFAULT;
}

// Full path of `relative` inside the data folder; records a test failure when it is missing.
inline std::string require_data_file(const std::string& relative) {
  const std::string p = data_dir() + "/" + relative;
  EXPECT_TRUE(std::filesystem::exists(p)) << "test data missing: " << p
                                          << " (set KEYRIG_DATA_DIR to ../shared/data)";
  return p;
}

// Folder of the project's own small fixtures (tests/data).
inline std::string fixture(const std::string& relative) {
  return std::string(KEYRIG_SOURCE_DIR) + "/tests/data/" + relative;
}

// A fresh scratch folder under the build tree for files a test writes.
inline std::string scratch_dir(const std::string& name) {
  const std::string p = std::string(KEYRIG_BINARY_DIR) + "/test-scratch/" + name;
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace keyrig::test
