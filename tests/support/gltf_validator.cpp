#include "support/gltf_validator.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <sys/wait.h>

namespace keyrig::test {

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

}  // namespace

ValidatorReport run_gltf_validator(const std::string& path) {
  ValidatorReport report;
  const std::string cmd = "node " + shell_quote(std::string(KEYRIG_SOURCE_DIR) + "/tests/tools/validate_gltf.mjs") +
                          " " + shell_quote(path) + " 2>&1";
  std::FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) {
    report.messages = "cannot start: " + cmd;
    return report;
  }
  std::string out;
  std::array<char, 4096> chunk{};
  std::size_t got = 0;
  while ((got = std::fread(chunk.data(), 1, chunk.size(), pipe)) > 0) out.append(chunk.data(), got);
  const int status = ::pclose(pipe);
  if (status != 0) {
    report.messages = "validator failed (status " + std::to_string(status) + "): " + out;
    return report;
  }
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  if (j.is_discarded() || !j.contains("issues")) {
    report.messages = "validator output is not a report: " + out.substr(0, 500);
    return report;
  }
  const nlohmann::json& issues = j["issues"];
  report.errors = issues.value("numErrors", -1);
  report.warnings = issues.value("numWarnings", -1);
  if (issues.contains("messages") && issues["messages"].is_array())
    for (const auto& m : issues["messages"]) {
      const int severity = m.value("severity", -1);
      report.messages += (severity == 0 ? "error " : severity == 1 ? "warning " : "info ") +
                         m.value("code", std::string()) + " " + m.value("pointer", std::string()) +
                         " " + m.value("message", std::string()) + "\n";
    }
  report.ran = report.errors >= 0;
  return report;
}

}  // namespace keyrig::test
