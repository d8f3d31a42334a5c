#include "armstack/dds/topic.hpp"

#include <stdexcept>

namespace armstack::dds {

void validate_topic_name(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("empty DDS topic name");
  if (name.front() >= '0' && name.front() <= '9') {
    throw std::invalid_argument("DDS topic name '" + name + "' starts with a digit");
  }
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '/';
    if (!ok) {
      throw std::invalid_argument("DDS topic name '" + name + "' has '" + std::string(1, c) +
                                  "' at position " + std::to_string(i) +
                                  ": only letters, digits, '_' and '/' are allowed");
    }
  }
}

const dds_topic_descriptor_t* compiled_descriptor(std::string_view type_name) {
  static const dds_topic_descriptor_t* const kCompiled[] = {
      &armstack_GoalPose_desc,
      &armstack_CartesianTrajectory_desc,
      &armstack_JointTrajectory_desc,
      &armstack_MotorCommand_desc,
      &armstack_JointState_desc,
      &armstack_GoalStatus_desc,
      &armstack_ServiceHealth_desc,
      &armstack_IkRequest_desc,
      &armstack_IkReply_desc,
      &armstack_CancelRequest_desc,
      &armstack_Program_desc,
      &armstack_GripperCommand_desc,
      &armstack_GripperState_desc,
      &sensor_msgs_msg_dds__JointState__desc,
      &tf2_msgs_msg_dds__TFMessage__desc,
      &std_msgs_msg_dds__String__desc,
      &geometry_msgs_msg_dds__PoseStamped__desc,
      &action_msgs_msg_dds__GoalStatusArray__desc,
      &rcl_interfaces_msg_dds__Log__desc,
      &foxglove_FrameTransforms_desc,
      &foxglove_SceneUpdate_desc,
  };
  for (const auto* d : kCompiled) {
    if (type_name == d->m_typename) return d;
  }
  return nullptr;
}

const MatchedWriters::Writer& MatchedWriters::of(dds_instance_handle_t writer) {
  if (const auto it = known_.find(writer); it != known_.end()) return it->second;
  static const Writer kUnknown;
  dds_builtintopic_endpoint_t* endpoint = dds_get_matched_publication_data(reader_, writer);
  if (endpoint == nullptr) return kUnknown;
  Writer known;
  void* data = nullptr;
  size_t size = 0;
  if (endpoint->qos != nullptr && dds_qget_userdata(endpoint->qos, &data, &size) && data) {
    known.user_data.assign(static_cast<const char*>(data), size);
  }
  dds_free(data);
  known.partitions = partitions_of(endpoint->qos);
  dds_builtintopic_free_endpoint(endpoint);
  return known_.emplace(writer, std::move(known)).first->second;
}

uint32_t publication_matched(dds_entity_t writer) {
  dds_publication_matched_status_t status;
  check(dds_get_publication_matched_status(writer, &status), "get publication matched status");
  return status.current_count;
}

uint32_t subscription_matched(dds_entity_t reader) {
  dds_subscription_matched_status_t status;
  check(dds_get_subscription_matched_status(reader, &status), "get subscription matched status");
  return status.current_count;
}

bool wait_matched(const Participant& participant, dds_entity_t endpoint, uint32_t status_mask,
                  uint32_t count, std::chrono::nanoseconds timeout) {
  const bool is_writer = status_mask == DDS_PUBLICATION_MATCHED_STATUS;
  auto current = [&] {
    return is_writer ? publication_matched(endpoint) : subscription_matched(endpoint);
  };
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  // The endpoint itself triggers the waitset when its matched status changes.
  check(dds_set_status_mask(endpoint, status_mask), "set status mask");
  WaitSet waitset(participant);
  waitset.attach(endpoint, 0);
  while (current() < count) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    waitset.wait(left);
    uint32_t unused;  // reading the status resets the trigger
    (void)dds_take_status(endpoint, &unused, status_mask);
  }
  return true;
}

}  // namespace armstack::dds
