#include "armstack/testing/service_chain.hpp"

#include <fstream>

#include "armstack/launch/chain.hpp"

namespace armstack::testing {

ServiceChain::ServiceChain(ServiceChainOptions options) : options_(std::move(options)) {
  launch::ChainSpec spec;
  spec.robot_path = options_.robot_path;
  spec.all_in_one = options_.all_in_one;
  spec.gripper = options_.gripper;
  spec.max_restarts = 0;
  spec.arguments = options_.arguments;
  std::filesystem::create_directories(options_.logs);
  deployment_ = launch::chain_deployment(spec, options_.logs / "deployment.pbtxt");
  // This run's logs only (append() adds line by line).
  for (const auto& p : deployment_.processes)
    std::filesystem::remove(options_.logs / (p.name + ".log"));
  std::filesystem::remove(options_.logs / "launch.log");
  launch::SupervisorOptions supervised;
  supervised.domain = options_.domain;
  supervised.bin_dir = ARMSTACK_BIN_DIR;
  supervised.env = options_.env;
  supervised.on_line = [this](const std::string& who, const std::string& line) {
    append(who, line);
  };
  supervisor_ = std::make_unique<launch::BackgroundSupervisor>(deployment_, supervised);
}

ServiceChain::~ServiceChain() {
  (void)stop();
}

void ServiceChain::append(const std::string& who, const std::string& line) {
  const std::lock_guard lock(output_mutex_);
  output_[who] += line + "\n";
  std::ofstream(options_.logs / (who + ".log"), std::ios::app) << line << "\n";
}

bool ServiceChain::wait_ready(std::chrono::duration<double> timeout) {
  return supervisor_->wait_ready(timeout);
}

pid_t ServiceChain::pid(const std::string& process) {
  return supervisor_->with([&](launch::Supervisor& s) { return s.process(process).pid; });
}

void ServiceChain::signal(const std::string& process, int signal) {
  supervisor_->with([&](launch::Supervisor& s) { s.signal(process, signal); });
}

int ServiceChain::stop_process(const std::string& process) {
  return supervisor_->with([&](launch::Supervisor& s) { return s.stop_process(process); });
}

std::string ServiceChain::output(const std::string& process) const {
  const std::lock_guard lock(output_mutex_);
  const auto it = output_.find(process);
  return it == output_.end() ? std::string() : it->second;
}

std::string ServiceChain::logs() const {
  const std::lock_guard lock(output_mutex_);
  std::string text;
  for (const auto& [who, lines] : output_) text += "---- " + who + "\n" + lines;
  return text;
}

std::string ServiceChain::stop() {
  if (!supervisor_) return "";
  // Judged: the processes still running now (one the test killed is its own).
  const auto before = supervisor_->with([](launch::Supervisor& s) { return s.processes(); });
  (void)supervisor_->stop();
  const auto after = supervisor_->with([](launch::Supervisor& s) { return s.processes(); });
  supervisor_.reset();
  std::string problems;
  for (size_t i = 0; i < before.size() && i < after.size(); ++i) {
    if (before[i].pid <= 0) continue;
    const int code = after[i].last_exit.value_or(-1);
    if (code != 0) {
      problems += before[i].name + " (pid " + std::to_string(before[i].pid) +
                  ") did not stop cleanly: exit " + std::to_string(code) + "\n";
    }
  }
  return problems;
}

}  // namespace armstack::testing
