// The controller's CSV log: rows read back exactly, and a loop that outruns
// the file thread drops rows (counted) instead of waiting.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "armstack/services/control_log.hpp"

namespace armstack::services {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::getpid()) + ".csv"))
      .string();
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

size_t data_rows(const std::vector<std::string>& lines) {
  size_t n = 0;
  for (const auto& l : lines) n += !l.empty() && l[0] != '#' && l.rfind("t_s,", 0) != 0;
  return n;
}

TEST(ControlLog, RowsReadBackExactlyInOrder) {
  const std::string path = temp_path("control_log_rows");
  std::vector<ControlLogJoint> row(2);
  {
    ControlLog log(path, "arm3r", {0, 2}, 1000.0);
    for (int i = 0; i < 1500; ++i) {
      row[0].q_ref = 0.1 * i + 1.0 / 3.0;
      row[1].applied_nm = -i * 1e-7;
      row[1].saturated = i % 2 == 0;
      log.write(1.0 + i * 1e-3, 7, row);
      if (i % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
    EXPECT_EQ(log.dropped_rows(), 0u);
  }
  const auto lines = lines_of(path);
  ASSERT_GE(lines.size(), 5u);
  EXPECT_EQ(lines[0], "# armstack control log v1");
  EXPECT_EQ(lines[2], "# joints: 0,2");
  EXPECT_EQ(data_rows(lines), 1500u);
  // Row 1234: the values come back bit for bit.
  std::stringstream fields(lines[5 + 1234]);
  std::vector<std::string> f;
  for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
  ASSERT_EQ(f.size(), 2u + 2u * 10u);
  EXPECT_EQ(f[1], "7");
  EXPECT_EQ(std::stod(f[2]), 0.1 * 1234 + 1.0 / 3.0);
  EXPECT_EQ(f[2 + 10 + 8], "1");
  EXPECT_EQ(std::stod(f[2 + 10 + 9]), -1234 * 1e-7);
  std::filesystem::remove(path);
}

TEST(ControlLog, ALoopAheadOfTheFileDropsAndCountsRows) {
  const std::string path = temp_path("control_log_drops");
  const uint64_t written = 4 * ControlLog::kRingRows;
  uint64_t dropped = 0;
  {
    ControlLog log(path, "arm3r", {0, 1, 2}, 1000.0);
    std::vector<ControlLogJoint> row(3);
    // Microseconds for all of them; the file thread formats ~1 row/us at best.
    for (uint64_t i = 0; i < written; ++i) log.write(double(i), 1, row);
    dropped = log.dropped_rows();
  }
  const auto lines = lines_of(path);
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(data_rows(lines) + dropped, written) << "every row is either in the file or counted";
  EXPECT_EQ(lines.back(), "# dropped_rows: " + std::to_string(dropped));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace armstack::services
