#pragma once
// IkRequest/IkReply <-> model::IkQuery/IkAnswer, for the ik service and its clients.
#include <string>
#include <vector>

#include "armstack/dds/topic.hpp"
#include "armstack/model/ik_answer.hpp"

namespace armstack::services {

model::IkQuery to_query(const armstack_IkRequest& request);
armstack_IkRequest to_request(uint64_t request_id, const model::IkQuery& query);

// Error from a reply (code + message), or the answer.
kinematics::Expected<model::IkAnswer> from_reply(const armstack_IkReply& reply, bool five_bar);

// Fills `reply`; its sequences point into `storage`, which must outlive the write.
class IkReplyBuilder {
 public:
  const armstack_IkReply& build(uint64_t request_id,
                                const kinematics::Expected<model::IkAnswer>& answer);

 private:
  armstack_IkReply reply_{};
  std::vector<armstack_IkSolution> solutions_;
  std::vector<std::vector<double>> storage_;
};

}  // namespace armstack::services
