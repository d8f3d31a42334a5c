// armstack security init / check / config: a deployment's DDS-Security keystore.
#include <iostream>

#include "armstack/config/deployment.hpp"
#include "armstack/dds/entity.hpp"
#include "armstack/launch/security.hpp"
#include "commands.hpp"

namespace armstack::cli {
namespace {

struct SecurityCommandOptions {
  std::string dir;
  std::string deployment;
  std::optional<uint32_t> domain;
  bool force = false;
  int valid_days = 365;
  std::string identity;
};

uint32_t domain_of(const SecurityCommandOptions& o, const config::LoadedDeployment& d) {
  return o.domain.value_or(d.proto.dds().domain());
}

int print(const launch::SecurityReport& report) {
  for (const auto& line : report.lines) std::cout << line << "\n";
  for (const auto& p : report.problems) std::cerr << "problem: " << p << "\n";
  if (!report.problems.empty()) {
    std::cerr << report.problems.size() << " problem" << (report.problems.size() > 1 ? "s" : "")
              << " in the keystore\n";
    return kFailure;
  }
  return kOk;
}

}  // namespace

Run add_security_command(CLI::App& app) {
  auto o = std::make_shared<SecurityCommandOptions>();
  app.require_subcommand(1);
  const auto common = [&](CLI::App* sub) {
    sub->add_option("dir", o->dir, "keystore folder")->required();
    sub->add_option("--deployment", o->deployment, "deployment (.pbtxt) whose processes it serves")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("--domain", o->domain, "DDS domain id (default: the deployment's)")
        ->check(CLI::Range(0u, 232u));
  };
  CLI::App* init = app.add_subcommand(
      "init",
      "create the CA, governance, and an identity with least-privilege permissions for every "
      "process (and operator, recorder, replayer, launcher); keeps what holds");
  common(init);
  init->add_flag("--force", o->force, "renew the CA and every identity");
  init->add_option("--valid-days", o->valid_days, "validity of new certificates and grants")
      ->check(CLI::Range(1, 3650));
  CLI::App* check = app.add_subcommand(
      "check", "verify signatures, expiry, and that permissions cover each process's topics");
  common(check);
  CLI::App* config = app.add_subcommand(
      "config", "print an identity's <Security> element for a hand-written Cyclone DDS config");
  config->add_option("dir", o->dir, "keystore folder")->required();
  config->add_option("--identity", o->identity, "identity (a process name, operator, …)")
      ->required();
  return [o, init, check, config]() -> int {
    if (*config) {
      std::cout << dds::security_config_xml(security::Keystore(o->dir).files(o->identity));
      return kOk;
    }
    const auto d = config::load_deployment(o->deployment);
    if (*init) {
      security::InitOptions options;
      options.force = o->force;
      options.valid_days = o->valid_days;
      return print(launch::init_security(o->dir, d, domain_of(*o, d), options));
    }
    (void)check;
    return print(launch::check_security(o->dir, d, domain_of(*o, d)));
  };
}

}  // namespace armstack::cli
