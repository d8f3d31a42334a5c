#pragma once
// What the Fast DDS tests share: whether the peer was built, its JSON lines,
// and a log folder per test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "armstack/testing/process.hpp"

namespace armstack::testing {

inline constexpr const char* kNoFastdds =
    "fastdds_peer was not built: fastddsgen or libfastrtps-dev is missing (scripts/setup "
    "installs them)";

inline bool fastdds_peer_built() {
  return ::access(bin("fastdds_peer").c_str(), X_OK) == 0;
}

// Every line of `text` that is a JSON object.
inline std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line.front() != '{') continue;
    lines.push_back(nlohmann::json::parse(line));
  }
  return lines;
}

inline std::string test_logs_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/logs/" +
                          info->test_suite_name() + "." + info->name();
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace armstack::testing
