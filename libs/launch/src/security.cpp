#include "armstack/launch/security.hpp"

#include <map>
#include <set>

#include "armstack/runtime/topics.hpp"

namespace armstack::launch {
namespace fs = std::filesystem;
namespace topics = runtime::topics;
using security::Access;
using security::describe;
using security::Grant;
using security::TopicRule;

namespace {

// Rules from (topic, partitions) pairs: one rule per partition set, topics
// in the order first seen, no duplicates.
class RuleSet {
 public:
  void add(const std::string& topic, const std::vector<std::string>& partitions = {}) {
    auto [it, fresh] = index_.try_emplace(partitions, rules_.size());
    if (fresh) rules_.push_back({{}, partitions});
    auto& t = rules_[it->second].topics;
    if (std::find(t.begin(), t.end(), topic) == t.end()) t.push_back(topic);
  }
  [[nodiscard]] std::vector<TopicRule> rules() const { return rules_; }

 private:
  std::vector<TopicRule> rules_;
  std::map<std::vector<std::string>, size_t> index_;
};

const std::vector<std::string> kEveryPartition{"*"};

Grant make_grant(std::string identity, uint32_t domain, const RuleSet& publish,
                 const RuleSet& subscribe) {
  Grant g;
  g.identity = std::move(identity);
  g.domain = domain;
  g.publish = publish.rules();
  g.subscribe = subscribe.rules();
  return g;
}

Grant process_grant(const config::PlannedProcess& p, const config::LoadedDeployment& d,
                    uint32_t domain) {
  RuleSet publish;
  RuleSet subscribe;
  const size_t joint_count = d.robots.at(p.robot_name).joint_count();
  for (const auto& service : p.services) {
    if (service == "ros2_bridge") {
      throw config::ConfigError("process '" + p.name +
                                "' runs the ros2_bridge, which speaks ROS 2's plain topics: DDS "
                                "Security would refuse them; run it without --security");
    }
    if (service == "foxglove") {
      // The live view reads everything and, for its clients, sends what the
      // operator may: goals, programs, cancels (its port is loopback's
      // unless the deployment asks for another address).
      subscribe.add("*", kEveryPartition);
      for (const auto leaf : {topics::kGoal, topics::kProgram, topics::kCancel, topics::kHealth}) {
        publish.add(topics::name(p.robot_name, leaf));
      }
      continue;
    }
    if (service == "logger") {  // a recorder as a service
      subscribe.add("*", kEveryPartition);
      publish.add(topics::name(p.robot_name, topics::kHealth));
      continue;
    }
    for (const auto& e : topics::endpoints_of(service)) {
      const std::string topic = topics::name(p.robot_name, e.leaf);
      const auto partitions = e.per_joint ? topics::joint_partitions(p.joints, joint_count)
                                          : std::vector<std::string>{};
      (e.use == topics::Use::write ? publish : subscribe).add(topic, partitions);
    }
  }
  return make_grant(p.name, domain, publish, subscribe);
}

}  // namespace

std::vector<Grant> deployment_grants(const config::LoadedDeployment& d, uint32_t domain) {
  std::vector<Grant> grants;
  std::set<std::string> names;
  for (const auto& p : d.processes) {
    grants.push_back(process_grant(p, d, domain));
    names.insert(p.name);
  }
  RuleSet operator_publish;
  RuleSet read_everything;
  read_everything.add("*", kEveryPartition);
  RuleSet launcher_subscribe;
  for (const auto& [robot, config] : d.robots) {
    for (const auto leaf : {topics::kGoal, topics::kProgram, topics::kCancel, topics::kIkRequest}) {
      operator_publish.add(topics::name(robot, leaf));
    }
    launcher_subscribe.add(topics::name(robot, topics::kHealth));
  }
  RuleSet write_everything;
  write_everything.add("*", kEveryPartition);
  const Grant extra[] = {
      make_grant(kOperator, domain, operator_publish, read_everything),
      make_grant(kRecorder, domain, {}, read_everything),
      make_grant(kReplayer, domain, write_everything, read_everything),
      make_grant(kLauncher, domain, {}, launcher_subscribe),
  };
  for (const auto& grant : extra) {
    if (names.count(grant.identity) != 0) {
      throw config::ConfigError(d.path.string() + ": a process is named '" + grant.identity +
                                "', the name of a DDS-Security identity every deployment has; "
                                "rename the process");
    }
    grants.push_back(grant);
  }
  return grants;
}

SecurityReport init_security(const fs::path& dir, const config::LoadedDeployment& d,
                             uint32_t domain, const security::InitOptions& options) {
  SecurityReport report;
  security::Keystore store(dir);
  const std::string ca = store.ensure_ca(options);
  report.lines.push_back("CA " + (dir / "ca" / "cert.pem").string() + ": " + ca);
  // Renewing the CA invalidates everything it signed.
  security::InitOptions rest = options;
  rest.force = options.force || ca == "renewed";
  report.lines.push_back("governance " + (dir / "governance.p7s").string() + " (domain " +
                         std::to_string(domain) + "): " + store.ensure_governance(domain, rest));
  for (const auto& grant : deployment_grants(d, domain)) {
    report.lines.push_back("identity " + grant.identity + ": " +
                           store.ensure_identity(grant, rest));
  }
  const auto checked = check_security(dir, d, domain);
  report.problems = checked.problems;
  return report;
}

SecurityReport check_security(const fs::path& dir, const config::LoadedDeployment& d,
                              uint32_t domain) {
  SecurityReport report;
  security::Keystore store(dir);
  if (!store.has_ca()) {
    report.problems.push_back("no keystore at " + dir.string() +
                              ": create it with `armstack security init " + dir.string() +
                              " --deployment " + d.path.string() + "`");
    return report;
  }
  const auto now = security::Clock::now();
  for (const auto& wanted : deployment_grants(d, domain)) {
    const auto files = store.files(wanted.identity);
    auto problems = security::check_identity(files, domain, now);
    Grant held;
    if (problems.empty()) {
      held = security::read_grant(files);
      const auto cover = [&](Access access, const std::vector<TopicRule>& rules) {
        for (const auto& rule : rules) {
          for (const auto& topic : rule.topics) {
            if (!held.allows(access, topic, rule.partitions)) {
              problems.push_back(files.permissions.string() + " does not let " + wanted.identity +
                                 (access == Access::kPublish ? " publish " : " subscribe to ") +
                                 describe({{topic}, rule.partitions}) +
                                 ", which its services need; run `armstack security init` to "
                                 "update it");
            }
          }
        }
      };
      cover(Access::kPublish, wanted.publish);
      cover(Access::kSubscribe, wanted.subscribe);
    }
    if (problems.empty()) {
      const auto days =
          std::chrono::duration_cast<std::chrono::hours>(held.validity.not_after - now).count() /
          24;
      std::string rights;
      for (const auto& r : held.publish) rights += (rights.empty() ? "" : "; ") + describe(r);
      report.lines.push_back("identity " + wanted.identity + ": ok, " + held.subject +
                             ", valid for " + std::to_string(days) + " more days, publishes " +
                             (rights.empty() ? std::string("nothing") : rights));
    }
    report.problems.insert(report.problems.end(), problems.begin(), problems.end());
  }
  return report;
}

fs::path security_dir(const config::LoadedDeployment& d) {
  if (!d.proto.has_security() || d.proto.security().dir().empty()) return {};
  return fs::path(d.proto.security().dir());
}

}  // namespace armstack::launch
