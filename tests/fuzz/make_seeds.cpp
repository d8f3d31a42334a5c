// fuzz_make_seeds OUT_DIR: seed inputs for fuzz_cdr and fuzz_service_handlers,
// real samples of every topic type serialized by Cyclone DDS itself (written
// with the compiled types on a private domain and taken back as CDR), among
// them the hostile values the services must refuse (NaN, 1e308, lengths
// that disagree). Writes OUT_DIR/fuzz_cdr/* and OUT_DIR/fuzz_service_handlers/*.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "armstack/dds/topic.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/runtime/domain_claim.hpp"
#include "armstack/runtime/topics.hpp"
#include "fuzz_serdata.hpp"
#include "fuzz_support.hpp"
#include "service_topics.hpp"

namespace {

namespace fs = std::filesystem;
namespace dds = armstack::dds;
namespace topics = armstack::runtime::topics;
using namespace std::chrono_literals;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <size_t N>
void put(char (&to)[N], const std::string& text) {
  std::snprintf(to, N, "%s", text.c_str());
}

dds_sequence_double doubles(std::vector<double>& v) {
  return {static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), v.data(), false};
}

// The bytes Cyclone puts on the wire for `sample` (header included).
template <class T>
std::vector<uint8_t> serialize(const dds::Participant& participant, const std::string& topic,
                               T sample) {
  dds::Writer<T> writer(participant, topic, dds::profile("command"));
  dds::Reader<T> reader(participant, topic, dds::profile("command"));
  writer.write(sample);
  ddsi_serdata* taken = armstack::fuzz::take_serdata(reader.handle(), "fuzz_make_seeds", topic);
  std::vector<uint8_t> bytes(ddsi_serdata_size(taken));
  ddsi_serdata_to_ser(taken, 0, bytes.size(), bytes.data());
  ddsi_serdata_unref(taken);
  return bytes;
}

class Seeds {
 public:
  explicit Seeds(fs::path out)
      : out_(std::move(out)), participant_(dds::DomainOptions{*claim_.id(), {}}) {
    const std::string idl =
        armstack::fuzz::read_file(armstack::fuzz::source_dir() / "idl/armstack.idl");
    const auto whole = armstack::dyntype::parse_idl(idl);
    for (const auto& name : whole.definition_order()) {
      if (std::holds_alternative<armstack::dyntype::StructType>(whole.at(name))) {
        structs_.push_back(name);
      }
    }
    fs::create_directories(out_ / "fuzz_cdr");
    fs::create_directories(out_ / "fuzz_service_handlers");
  }

  // One sample of topic `index` (service_topics.hpp order), IDL type `type`.
  template <class T>
  void add(size_t topic_index, const std::string& type, const std::string& label, T sample) {
    const auto bytes = serialize(participant_, "seeds/" + label, sample);
    size_t type_index = 0;
    while (type_index < structs_.size() && structs_[type_index] != type) ++type_index;
    if (type_index == structs_.size()) armstack::fuzz::bug("fuzz_make_seeds", "no type " + type);
    write(out_ / "fuzz_cdr" / label, static_cast<uint8_t>(type_index), bytes);
    write(out_ / "fuzz_service_handlers" / label, static_cast<uint8_t>(topic_index), bytes);
  }

 private:
  static void write(const fs::path& path, uint8_t first, const std::vector<uint8_t>& bytes) {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.put(static_cast<char>(first));
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  }
  fs::path out_;
  armstack::runtime::DomainClaim claim_ = armstack::runtime::DomainClaim::first_free(1, 230);
  dds::Participant participant_;
  std::vector<std::string> structs_;
};

// Index of each topic in service_topics.hpp.
enum TopicIndex : size_t {
#define ARMSTACK_INDEX(Type, leaf, profile) leaf##_index,
  ARMSTACK_FUZZ_SERVICE_TOPICS(ARMSTACK_INDEX)
#undef ARMSTACK_INDEX
};

}  // namespace

static int make(const char* out_dir) {
  Seeds seeds(out_dir);
  armstack_GoalPose goal{};
  goal.goal_id = 7;
  goal.position = {0.35, 0.2, 0.5};
  goal.duration_s = 1.0;
  seeds.add(kGoal_index, "armstack::GoalPose", "goal_lin", goal);
  goal.motion = armstack_MOTION_PTP;
  goal.time_law = armstack_LAW_SCURVE;
  seeds.add(kGoal_index, "armstack::GoalPose", "goal_ptp", goal);
  goal.position = {kNaN, 0.2, 1e308};
  seeds.add(kGoal_index, "armstack::GoalPose", "goal_nan", goal);

  std::vector<armstack_ProgramStep> steps(3);
  steps[0].type = armstack_STEP_MOVE;
  put(steps[0].label, "move P1 (LIN)");
  steps[0].target = {0.3, -0.2, 0.45};
  steps[0].duration_s = 1.0;
  steps[1].type = armstack_STEP_GRIPPER;
  steps[1].gripper_close = true;
  steps[2].type = armstack_STEP_WAIT;
  steps[2].duration_s = 0.2;
  armstack_Program program{};
  program.program_id = 8;
  put(program.name, "seed");
  program.steps = {3, 3, steps.data(), false};
  seeds.add(kProgram_index, "armstack::Program", "program", program);

  armstack_CancelRequest cancel{};
  cancel.goal_id = 7;
  seeds.add(kCancel_index, "armstack::CancelRequest", "cancel", cancel);
  armstack_GripperCommand grip{};
  grip.goal_id = 9;
  grip.close = true;
  seeds.add(kGripperCommand_index, "armstack::GripperCommand", "gripper_command", grip);
  armstack_GripperState grip_state{};
  grip_state.width_m = 0.02;
  grip_state.closed = true;
  seeds.add(kGripperState_index, "armstack::GripperState", "gripper_state", grip_state);

  std::vector<armstack_CartesianPoint> points(3);
  for (size_t i = 0; i < points.size(); ++i) {
    points[i].time_from_start_s = 0.5 * static_cast<double>(i);
    points[i].position = {0.3, -0.2 + 0.1 * static_cast<double>(i), 0.45};
    points[i].velocity = {0, 0.2, 0};
  }
  std::vector<double> start_joints = {0, 0.5, -0.5};
  armstack_CartesianTrajectory cart{};
  cart.goal_id = 10;
  cart.plan_seq = 1;
  cart.start_joints = doubles(start_joints);
  cart.points = {3, 3, points.data(), false};
  seeds.add(kCartesianTrajectory_index, "armstack::CartesianTrajectory", "cartesian_trajectory",
            cart);

  std::vector<double> times = {0, 0.5, 1.0};
  std::vector<double> positions = {0, 0, 0, 0.1, 0.1, 0.1, 0.2, 0.2, 0.2};
  std::vector<double> zeros(9, 0.0);
  armstack_JointTrajectory joints{};
  joints.goal_id = 11;
  joints.plan_seq = 2;
  joints.joint_count = 3;
  joints.time_from_start_s = doubles(times);
  joints.positions = doubles(positions);
  joints.velocities = doubles(zeros);
  joints.accelerations = doubles(zeros);
  seeds.add(kJointTrajectory_index, "armstack::JointTrajectory", "joint_trajectory", joints);
  joints.joint_count = 4;  // lengths that disagree with the count
  seeds.add(kJointTrajectory_index, "armstack::JointTrajectory", "joint_trajectory_bad_count",
            joints);

  armstack_MotorCommand command{};
  command.joint = 1;
  command.goal_id = 11;
  command.torque_nm = 0.5;
  command.reference_rad = 0.1;
  seeds.add(kMotorCommand_index, "armstack::MotorCommand", "motor_command", command);
  command.joint = 7;  // a joint the robot does not have
  command.torque_nm = kNaN;
  seeds.add(kMotorCommand_index, "armstack::MotorCommand", "motor_command_bad", command);

  armstack_JointState state{};
  state.joint = 2;
  state.position_rad = 0.3;
  state.velocity = 0.1;
  seeds.add(kJointState_index, "armstack::JointState", "joint_state", state);

  armstack_GoalStatus status{};
  status.goal_id = 7;
  status.state = armstack_GOAL_EXECUTING;
  put(status.text, "executing");
  put(status.stage, "controller");
  status.progress = 0.5;
  seeds.add(kGoalStatus_index, "armstack::GoalStatus", "goal_status", status);

  armstack_IkRequest ik{};
  ik.request_id = 12;
  ik.position = {0.3, 0.1, 0.4};
  ik.has_velocity = true;
  ik.velocity = {0.1, 0, 0};
  seeds.add(kIkRequest_index, "armstack::IkRequest", "ik_request", ik);

  armstack_ServiceHealth health{};
  put(health.service, "controller");
  health.instance = 4242;
  health.state = armstack_SERVICE_READY;
  seeds.add(kHealth_index, "armstack::ServiceHealth", "health", health);
  std::printf("seeds written to %s\n", out_dir);
  return 0;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds OUT_DIR\n");
    return 2;
  }
  try {
    return make(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
}
