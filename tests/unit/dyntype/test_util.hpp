#pragma once
// Shared by the dyntype tests: the project IDL text, a loopback participant
// on a domain of its own, and raw serialized samples as a recorder sees them.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "armstack/dds/entity.hpp"
#include "armstack/dds/error.hpp"
#include "armstack/dds/qos.hpp"
#include "armstack/testing/test_domain.hpp"

namespace armstack::dyntype::testing {

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string armstack_idl() {
  const std::string text = read_file(std::string(ARMSTACK_SOURCE_DIR) + "/idl/armstack.idl");
  EXPECT_FALSE(text.empty());
  return text;
}

// A participant with the project's built-in loopback configuration.
class DdsTest : public ::testing::Test {
 protected:
  armstack::testing::TestDomain domain_;
  armstack::dds::Participant participant_{armstack::dds::DomainOptions{domain_.id(), {}}};

  dds_entity_t topic(const dds_topic_descriptor_t* desc, const std::string& name) {
    topics_.emplace_back(armstack::dds::check(
        dds_create_topic(participant_.handle(), desc, name.c_str(), nullptr, nullptr),
        "create topic " + name));
    return topics_.back().handle();
  }

  // Writes `sample` on a new topic and returns it as a reader's dds_takecdr
  // gets it: the serialized bytes with the 4-byte encapsulation header.
  std::vector<uint8_t> serialized(const dds_topic_descriptor_t* desc, const std::string& name,
                                  const void* sample) {
    const dds_entity_t t = topic(desc, name);
    const armstack::dds::QosProfile& profile = armstack::dds::profile("trajectory");
    const armstack::dds::Qos rqos(profile, armstack::dds::EndpointKind::reader);
    const armstack::dds::Qos wqos(profile, armstack::dds::EndpointKind::writer);
    armstack::dds::Entity reader(armstack::dds::check(
        dds_create_reader(participant_.handle(), t, rqos.get(), nullptr), "create reader"));
    armstack::dds::Entity writer(armstack::dds::check(
        dds_create_writer(participant_.handle(), t, wqos.get(), nullptr), "create writer"));
    armstack::dds::check(dds_write(writer.handle(), sample), "write");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < deadline) {
      ddsi_serdata* data = nullptr;
      dds_sample_info_t info;
      const dds_return_t n = dds_takecdr(reader.handle(), &data, 1, &info, DDS_ANY_STATE);
      if (n > 0) {
        std::vector<uint8_t> bytes(ddsi_serdata_size(data));
        ddsi_serdata_to_ser(data, 0, bytes.size(), bytes.data());
        ddsi_serdata_unref(data);
        if (info.valid_data) return bytes;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
    }
    ADD_FAILURE() << "no sample on " << name;
    return {};
  }

 private:
  std::vector<armstack::dds::Entity> topics_;
};

}  // namespace armstack::dyntype::testing
