// `armstack accuracy`: the ISO 9283 positioning test end to end. It starts
// the deployment itself (by PID, on the test's domain), visits the poses,
// writes accuracy.csv and accuracy.json, and stops everything it started.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "armstack/testing/process.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

std::string out_dir() {
  const std::string dir = std::string(ARMSTACK_TEST_OUTPUT_DIR) + "/accuracy/" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Row {
  int cycle;
  std::string pose;
  double c[3], x[3], error_mm;
};

std::vector<Row> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  EXPECT_EQ(line.rfind("cycle,pose,commanded_x_m", 0), 0u) << line;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    EXPECT_EQ(cells.size(), 9u) << line;
    if (cells.size() != 9) continue;
    Row r{};
    r.cycle = std::stoi(cells[0]);
    r.pose = cells[1];
    for (int k = 0; k < 3; ++k) {
      r.c[k] = std::stod(cells[2 + k]);
      r.x[k] = std::stod(cells[5 + k]);
    }
    r.error_mm = std::stod(cells[8]);
    rows.push_back(r);
  }
  return rows;
}

testing::CommandResult accuracy(std::vector<std::string> args) {
  args.insert(args.begin(), {testing::bin("armstack"), "accuracy"});
  return testing::run_command(args, {}, 55s);
}

TEST(Accuracy, Arm3RAllInOneThreeCycles) {
  testing::TestDomain domain;
  const std::string dir = out_dir();
  const auto r = accuracy({"--deployment", testing::source_path("deploy/all_in_one.pbtxt"),
                           "--poses", testing::source_path("deploy/poses/iso9283_arm3r.pbtxt"),
                           "--cycles", "3", "-o", dir, "--domain", std::to_string(domain.id())});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << read(dir + "/launch.log");
  EXPECT_NE(r.out.find("RP mm"), std::string::npos) << r.out;  // the table

  // Nothing the launcher started is left running.
  const std::string log = read(dir + "/launch.log");
  const std::regex started(R"(started \S+ \(pid (\d+)\))");
  int processes = 0;
  for (std::sregex_iterator it(log.begin(), log.end(), started), end; it != end; ++it) {
    ++processes;
    const pid_t pid = static_cast<pid_t>(std::stoi((*it)[1]));
    EXPECT_TRUE(::kill(pid, 0) != 0 && errno == ESRCH) << "pid " << pid << " still runs";
  }
  EXPECT_GE(processes, 1) << log;
  EXPECT_NE(log.find("all services ready"), std::string::npos) << log;

  const auto rows = read_csv(dir + "/accuracy.csv");
  ASSERT_EQ(rows.size(), 15u);
  const json j = json::parse(read(dir + "/accuracy.json"));
  EXPECT_EQ(j["deployment"], "all_in_one");
  EXPECT_EQ(j["robot"], "arm3r");
  EXPECT_EQ(j["cycles"], 3);
  ASSERT_EQ(j["poses"].size(), 5u);

  // Recompute AP and RP (ISO 9283) from the CSV.
  std::map<std::string, std::vector<const Row*>> by_pose;
  for (const auto& row : rows) by_pose[row.pose].push_back(&row);
  std::vector<double> distances, aps;
  for (const auto& p : j["poses"]) {
    const std::string name = p["name"];
    SCOPED_TRACE(name);
    const auto& visits = by_pose[name];
    ASSERT_EQ(visits.size(), 3u);
    double bary[3] = {0, 0, 0};
    for (const Row* v : visits) {
      for (int k = 0; k < 3; ++k) bary[k] += v->x[k] / 3;
      EXPECT_NEAR(v->error_mm,
                  1e3 * std::hypot(v->x[0] - v->c[0], v->x[1] - v->c[1], v->x[2] - v->c[2]), 1e-5);
    }
    const double* c = visits[0]->c;
    const double ap = 1e3 * std::hypot(bary[0] - c[0], bary[1] - c[1], bary[2] - c[2]);
    std::vector<double> l;
    for (const Row* v : visits) {
      l.push_back(1e3 * std::hypot(v->x[0] - bary[0], v->x[1] - bary[1], v->x[2] - bary[2]));
    }
    const double l_mean = (l[0] + l[1] + l[2]) / 3;
    double ss = 0;
    for (double v : l) ss += (v - l_mean) * (v - l_mean);
    const double rp = l_mean + 3 * std::sqrt(ss / 2);

    ASSERT_TRUE(p["AP_mm"].is_number() && p["RP_mm"].is_number()) << p.dump();
    const double json_ap = p["AP_mm"], json_rp = p["RP_mm"];
    EXPECT_TRUE(std::isfinite(json_ap) && std::isfinite(json_rp));
    EXPECT_LT(json_ap, 1.0);
    EXPECT_GE(json_rp, 0.0);
    // The CSV keeps 1e-9 m (1e-6 mm) per coordinate.
    EXPECT_NEAR(json_ap, ap, 1e-5);
    EXPECT_NEAR(json_rp, rp, 1e-5);
    EXPECT_NEAR(p["APx_mm"].get<double>(), 1e3 * (bary[0] - c[0]), 1e-5);
    EXPECT_NEAR(p["APy_mm"].get<double>(), 1e3 * (bary[1] - c[1]), 1e-5);
    EXPECT_NEAR(p["APz_mm"].get<double>(), 1e3 * (bary[2] - c[2]), 1e-5);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(p["commanded"][k].get<double>(), c[k], 1e-9);
      EXPECT_NEAR(p["barycentre"][k].get<double>(), bary[k], 1e-8);
    }
    const double distance = std::hypot(c[0], c[1], c[2]);  // arm3r: base at the origin
    EXPECT_NEAR(p["distance_from_base_m"].get<double>(), distance, 1e-9);
    distances.push_back(distance);
    aps.push_back(ap);
  }
  // Least-squares slope of AP over the distance from the base.
  double mx = 0, my = 0;
  for (size_t i = 0; i < aps.size(); ++i) {
    mx += distances[i] / 5;
    my += aps[i] / 5;
  }
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < aps.size(); ++i) {
    sxx += (distances[i] - mx) * (distances[i] - mx);
    sxy += (distances[i] - mx) * (aps[i] - my);
  }
  ASSERT_TRUE(j["AP_vs_distance"]["slope_mm_per_m"].is_number()) << j.dump();
  EXPECT_NEAR(j["AP_vs_distance"]["slope_mm_per_m"].get<double>(), sxy / sxx, 1e-3);
  const auto& r_json = j["AP_vs_distance"]["correlation"];
  if (r_json.is_number()) {
    EXPECT_LE(std::abs(r_json.get<double>()), 1.0 + 1e-12);
  }
}

TEST(Accuracy, AFailedGoalNamesPoseAndCycleAndStopsTheDeployment) {
  testing::TestDomain domain;
  const std::string dir = out_dir();
  // Both reachable, but the straight line from A to B passes the base axis
  // too close for the elbow's limit: the planner rejects the move to B.
  const std::string poses = dir + "/rejected.pbtxt";
  std::ofstream(poses) << "robot: \"arm3r\"\nmotion: LIN\n"
                          "poses { name: \"B\" x: -0.3 y: 0.001 z: 0.5 }\n"
                          "poses { name: \"A\" x: 0.3 y: 0.001 z: 0.5 }\n";
  const auto r = accuracy({"--deployment", "all_in_one", "--poses", poses, "--cycles", "2", "-o",
                           dir, "--domain", std::to_string(domain.id())});
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("goal for pose B in cycle 1 failed: rejected"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("stopped the deployment"), std::string::npos) << r.out;
  const std::string log = read(dir + "/launch.log");
  const std::regex started(R"(started \S+ \(pid (\d+)\))");
  for (std::sregex_iterator it(log.begin(), log.end(), started), end; it != end; ++it) {
    const pid_t pid = static_cast<pid_t>(std::stoi((*it)[1]));
    EXPECT_TRUE(::kill(pid, 0) != 0 && errno == ESRCH) << "pid " << pid << " still runs";
  }
  EXPECT_FALSE(fs::exists(dir + "/accuracy.json"));
}

TEST(Accuracy, BadInputIsAClearErrorBeforeAnythingStarts) {
  const std::string dir = out_dir();
  const std::string deployment = testing::source_path("deploy/all_in_one.pbtxt");
  const std::string poses = testing::source_path("deploy/poses/iso9283_arm3r.pbtxt");

  auto r = accuracy({"--deployment", deployment, "--poses", poses, "--cycles", "0", "-o", dir});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("--cycles must be at least 1"), std::string::npos) << r.err;

  const std::string unknown = dir + "/unknown_field.pbtxt";
  std::ofstream(unknown) << "robot: \"arm3r\"\nposes { name: \"P1\" x: 0.3 y: 0 z: 0.5 }\n"
                            "poses { name: \"P2\" x: 0.3 y: 0.1 z: 0.5 speed: 2 }\n";
  r = accuracy({"--deployment", deployment, "--poses", unknown, "--cycles", "1", "-o", dir});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(unknown + ":3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("speed"), std::string::npos) << r.err;

  const std::string far = dir + "/unreachable.pbtxt";
  std::ofstream(far) << "robot: \"arm3r\"\nposes { name: \"P1\" x: 0.3 y: 0 z: 0.5 }\n"
                        "poses { name: \"FAR\" x: 2.0 y: 0 z: 0.4 }\n";
  r = accuracy({"--deployment", deployment, "--poses", far, "--cycles", "1", "-o", dir});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find(far + ":3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pose 'FAR' is not reachable"), std::string::npos) << r.err;

  r = accuracy({"--deployment", "no_such_deployment", "--poses", poses, "--cycles", "1"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("no_such_deployment"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/launch.log"));  // nothing was started
}

}  // namespace
}  // namespace armstack
