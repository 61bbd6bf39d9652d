// Test helper: runs the Khronos glTF-Validator (npm package gltf-validator, installed in
// KEYRIG_SOURCE_DIR/node_modules) on a file through tests/tools/validate_gltf.mjs.
#pragma once

#include <string>

namespace keyrig::test {

struct ValidatorReport {
  int errors = -1;
  int warnings = -1;
  std::string messages;  // one line per issue: severity code pointer message (or the failure)
  bool ran = false;      // false when node, the package or the script failed: tests must FAIL
};

// Runs `node <KEYRIG_SOURCE_DIR>/tests/tools/validate_gltf.mjs path` and parses its report.
ValidatorReport run_gltf_validator(const std::string& path);

}  // namespace keyrig::test
