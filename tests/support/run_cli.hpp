// Test helper: runs the built `keyrig` executable and captures its exit code and output.
#pragma once

#include <string>
#include <vector>

namespace keyrig::test {

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Arguments are single-quoted for the shell; the binary is the one built with the tests.
CliResult run_cli(const std::vector<std::string>& args);

}  // namespace keyrig::test
