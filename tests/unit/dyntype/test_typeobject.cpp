// The model built from Cyclone's type information for the project's real
// topic types, compared with what idl/armstack.idl declares.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <optional>

#include "armstack.h"
#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/dyntype/typeobject.hpp"
#include "armstack/testing/process.hpp"
#include "dyntest.h"
#include "test_util.hpp"

namespace armstack::dyntype {
namespace {

struct TopicType {
  const dds_topic_descriptor_t* desc;
  const char* name;  // scoped IDL name
};

const TopicType kTopicTypes[] = {
    {&armstack_GoalPose_desc, "armstack::GoalPose"},
    {&armstack_CancelRequest_desc, "armstack::CancelRequest"},
    {&armstack_CartesianTrajectory_desc, "armstack::CartesianTrajectory"},
    {&armstack_JointTrajectory_desc, "armstack::JointTrajectory"},
    {&armstack_MotorCommand_desc, "armstack::MotorCommand"},
    {&armstack_JointState_desc, "armstack::JointState"},
    {&armstack_GoalStatus_desc, "armstack::GoalStatus"},
    {&armstack_IkRequest_desc, "armstack::IkRequest"},
    {&armstack_IkReply_desc, "armstack::IkReply"},
    {&armstack_Program_desc, "armstack::Program"},
    {&armstack_GripperCommand_desc, "armstack::GripperCommand"},
    {&armstack_GripperState_desc, "armstack::GripperState"},
    {&armstack_ServiceHealth_desc, "armstack::ServiceHealth"},
};

class DyntypeTypeObject : public testing::DdsTest {};

TEST_F(DyntypeTypeObject, EveryProjectTopicTypeMatchesTheIdl) {
  const TypeLibrary declared = parse_idl(testing::armstack_idl(), {"armstack::GoalStatus"});
  int n = 0;
  for (const auto& t : kTopicTypes) {
    SCOPED_TRACE(t.name);
    const dds_entity_t topic_handle = topic(t.desc, "dyntype/t" + std::to_string(n++));
    const TypeLibrary lib = library_from_entity(topic_handle);
    EXPECT_EQ(lib.top_level, t.name);
    // Every type Cyclone describes is the one the IDL declares: names,
    // member names and types, bounds, keys, enumerators and their values,
    // extensibility.
    for (const auto& [name, def] : lib.types()) {
      ASSERT_NE(declared.find(name), nullptr) << name;
      EXPECT_EQ(def, declared.at(name)) << name;
    }
    // Model -> IDL -> model is the identity.
    const std::string idl = to_idl(lib);
    EXPECT_EQ(parse_idl(idl, {t.name}), lib) << idl;
  }
}

TEST_F(DyntypeTypeObject, GoalStatusInDetail) {
  const TypeLibrary lib = library_from_entity(topic(&armstack_GoalStatus_desc, "dyntype/status"));
  // The struct and what it uses, nothing else.
  std::vector<std::string> names;
  for (const auto& [name, def] : lib.types()) names.push_back(name);
  EXPECT_EQ(names, (std::vector<std::string>{"armstack::GoalState", "armstack::GoalStatus",
                                             "armstack::ReasonCode", "armstack::SampleStamp"}));
  const StructType& s = lib.top();
  ASSERT_EQ(s.members.size(), 9u);
  EXPECT_EQ(s.members[3].name, "reason");
  EXPECT_EQ(s.members[3].type, TypeRef::named("armstack::ReasonCode"));
  EXPECT_EQ(s.members[4].type, TypeRef::string(160));
  EXPECT_EQ(s.members[8].type, TypeRef::primitive(Primitive::uint32));
  const auto& state = std::get<EnumType>(lib.at("armstack::GoalState"));
  EXPECT_EQ(state.bit_bound, 32);
  ASSERT_EQ(state.enumerators.size(), 6u);
  EXPECT_EQ(state.enumerators[5].name, "GOAL_PREEMPTED");
  EXPECT_EQ(state.enumerators[5].value, 5);
  EXPECT_EQ(lib.dependency_order().back(), "armstack::GoalStatus");
}

TEST_F(DyntypeTypeObject, KeysOfJointStateAndServiceHealth) {
  const TypeLibrary js = library_from_entity(topic(&armstack_JointState_desc, "dyntype/js"));
  for (const auto& m : js.top().members) EXPECT_EQ(m.key, m.name == "joint") << m.name;
  const TypeLibrary sh = library_from_entity(topic(&armstack_ServiceHealth_desc, "dyntype/sh"));
  for (const auto& m : sh.top().members) {
    EXPECT_EQ(m.key, m.name == "service" || m.name == "instance") << m.name;
  }
}

TEST_F(DyntypeTypeObject, TypedefsArraysEnumsAndExtensibility) {
  ParseOptions options;
  options.top_level = "dyntest::AllKinds";
  const TypeLibrary declared = parse_idl(
      testing::read_file(std::string(ARMSTACK_SOURCE_DIR) + "/tests/unit/dyntype/dyntest.idl"),
      options);
  const TypeLibrary lib = library_from_entity(topic(&dyntest_AllKinds_desc, "dyntype/all"));
  for (const auto& [name, def] : lib.types()) {
    if (name == "dyntest::AllKinds") continue;
    EXPECT_EQ(def, declared.at(name)) << name;
  }
  // Cyclone 0.10.2 describes int8 as char (TK_CHAR8) and uint8 as octet
  // (TK_BYTE); the rest matches the IDL.
  StructType expected = std::get<StructType>(declared.at("dyntest::AllKinds"));
  expected.members[2].type = TypeRef::primitive(Primitive::char8);
  expected.members[3].type = TypeRef::primitive(Primitive::octet);
  EXPECT_EQ(lib.top(), expected);

  EXPECT_EQ(std::get<AliasType>(lib.at("dyntest::Matrix3")).type,
            TypeRef::array(TypeRef::primitive(Primitive::float64), {3, 3}));
  EXPECT_EQ(std::get<AliasType>(lib.at("dyntest::ShortSeq")).type,
            TypeRef::sequence(TypeRef::primitive(Primitive::int16), 4));
  const auto& small = std::get<EnumType>(lib.at("dyntest::inner::Small"));
  EXPECT_EQ(small.bit_bound, 8);
  EXPECT_EQ(small.enumerators, (std::vector<Enumerator>{{"ONE", 1}, {"FIVE", 5}, {"SIX", 6}}));
  EXPECT_EQ(lib.top().members[17].type,
            TypeRef::array(TypeRef::named("dyntest::inner::Point"), {2}));
  EXPECT_EQ(lib.top().members[19].type, TypeRef::sequence(TypeRef::string(8), 3));

  const std::string idl = to_idl(lib);
  EXPECT_NE(idl.find("module dyntest {\n  typedef string<12> Name;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("  module inner {\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("    @bit_bound(8) enum Small {\n      @value(1) ONE,\n"
                     "      @value(5) FIVE,\n      SIX\n    };"),
            std::string::npos)
      << idl;
  EXPECT_NE(idl.find("    dyntest::inner::Point pts[2];\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("    int32 grid[2][3];\n"), std::string::npos) << idl;
  EXPECT_EQ(parse_idl(idl, options), lib) << idl;

  const TypeLibrary keyed = library_from_entity(topic(&dyntest_Keyed_desc, "dyntype/keyed"));
  EXPECT_EQ(keyed.top(), std::get<StructType>(declared.at("dyntest::Keyed")));
  const TypeLibrary app = library_from_entity(topic(&dyntest_Appendable_desc, "dyntype/app"));
  EXPECT_EQ(app.top().extensibility, Extensibility::appendable);
  EXPECT_EQ(app.top(), std::get<StructType>(declared.at("dyntest::Appendable")));
  EXPECT_NE(to_idl(app).find("@appendable struct Appendable {"), std::string::npos);
}

// A recorder's path: a writer in another process shows up in
// DCPSPublication with its type information; the model comes from the
// TypeObjects Cyclone fetches from it (type lookup, nothing local knows the
// type in this domain), then a reader on that type and the raw samples.
TEST_F(DyntypeTypeObject, RemoteWriterSeenThroughDcpsPublication) {
  const std::string topic_name = "dyntype/remote";
  armstack::dds::Entity builtin(armstack::dds::check(
      dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "create DCPSPublication reader"));
  std::filesystem::create_directories(ARMSTACK_TEST_OUTPUT_DIR);
  armstack::testing::Process publisher(
      {armstack::testing::bin("dyntype_publisher"), std::to_string(domain_.id()), topic_name, "30"},
      {}, std::filesystem::path(ARMSTACK_TEST_OUTPUT_DIR) / "dyntype_publisher.log");

  std::optional<TypeLibrary> lib;
  dds_topic_descriptor_t* descriptor = nullptr;
  std::string type_name;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!lib && std::chrono::steady_clock::now() < deadline) {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(builtin.handle(), samples, infos, 8, 8);
    ASSERT_GE(n, 0);
    for (dds_return_t i = 0; i < n; ++i) {
      auto* ep = static_cast<dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data || topic_name != ep->topic_name) continue;
      type_name = ep->type_name;
      const dds_typeinfo_t* info = nullptr;
      ASSERT_EQ(dds_builtintopic_get_endpoint_type_info(ep, &info), DDS_RETCODE_OK);
      ASSERT_NE(info, nullptr) << "a remote writer sends type information";
      // The type information lives in the loaned sample: use it before the
      // loan goes back.
      lib = library_from_typeinfo(participant_.handle(), info, std::chrono::seconds(5));
      ASSERT_EQ(dds_create_topic_descriptor(DDS_FIND_SCOPE_GLOBAL, participant_.handle(), info,
                                            DDS_SECS(5), &descriptor),
                DDS_RETCODE_OK);
    }
    if (n > 0) (void)dds_return_loan(builtin.handle(), samples, n);
    if (!lib) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(lib.has_value()) << "the writer never showed up: " << publisher.output();
  EXPECT_EQ(type_name, "armstack::JointTrajectory");
  EXPECT_EQ(lib->top_level, "armstack::JointTrajectory");
  const TypeLibrary declared = parse_idl(testing::armstack_idl(), {"armstack::JointTrajectory"});
  EXPECT_EQ(lib->top(), declared.top());
  EXPECT_EQ(lib->at("armstack::SampleStamp"), declared.at("armstack::SampleStamp"));
  EXPECT_EQ(lib->types().size(), 2u);

  // Raw samples of the discovered type, decoded with the discovered model.
  const dds_entity_t t = topic(descriptor, topic_name);
  dds_delete_topic_descriptor(descriptor);
  const armstack::dds::Qos qos(armstack::dds::profile("trajectory"),
                               armstack::dds::EndpointKind::reader);
  armstack::dds::Entity reader(armstack::dds::check(
      dds_create_reader(participant_.handle(), t, qos.get(), nullptr), "create reader"));
  const Codec codec(*lib);
  std::optional<nlohmann::ordered_json> sample;
  while (!sample && std::chrono::steady_clock::now() < deadline) {
    ddsi_serdata* data = nullptr;
    dds_sample_info_t info;
    if (dds_takecdr(reader.handle(), &data, 1, &info, DDS_ANY_STATE) > 0) {
      std::vector<uint8_t> bytes(ddsi_serdata_size(data));
      ddsi_serdata_to_ser(data, 0, bytes.size(), bytes.data());
      ddsi_serdata_unref(data);
      if (info.valid_data) sample = codec.to_json(bytes);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ASSERT_TRUE(sample.has_value()) << "no sample from the remote writer";
  EXPECT_GE((*sample)["stamp"]["seq"].get<uint64_t>(), 1u);
  EXPECT_EQ((*sample)["goal_id"], 99);
  EXPECT_EQ((*sample)["plan_seq"], 5);
  EXPECT_EQ((*sample)["joint_count"], 2);
  EXPECT_EQ((*sample)["time_from_start_s"].dump(), "[0.0,1.0]");
  EXPECT_EQ((*sample)["positions"].dump(), "[0.5,-0.5,1.5,-1.5]");
  EXPECT_EQ((*sample)["velocities"].dump(), "[]");
  publisher.stop();
}

// Cyclone 0.10.2 puts no type information into the DCPSPublication samples
// of writers in the same process: such a recorder takes the type from the
// entity instead.
TEST_F(DyntypeTypeObject, LocalWritersHaveNoTypeInformationInDcpsPublication) {
  const std::string topic_name = "dyntype/local";
  const dds_entity_t t = topic(&armstack_JointState_desc, topic_name);
  armstack::dds::Entity builtin(armstack::dds::check(
      dds_create_reader(participant_.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
      "create DCPSPublication reader"));
  armstack::dds::Entity writer(armstack::dds::check(
      dds_create_writer(participant_.handle(), t, nullptr, nullptr), "writer"));
  bool seen = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!seen && std::chrono::steady_clock::now() < deadline) {
    void* samples[8] = {};
    dds_sample_info_t infos[8];
    const dds_return_t n = dds_take(builtin.handle(), samples, infos, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      auto* ep = static_cast<dds_builtintopic_endpoint_t*>(samples[i]);
      if (!infos[i].valid_data || topic_name != ep->topic_name) continue;
      seen = true;
      const dds_typeinfo_t* info = nullptr;
      ASSERT_EQ(dds_builtintopic_get_endpoint_type_info(ep, &info), DDS_RETCODE_OK);
      EXPECT_EQ(info, nullptr);
      EXPECT_THROW((void)library_from_typeinfo(participant_.handle(), info), Error);
    }
    if (n > 0) (void)dds_return_loan(builtin.handle(), samples, n);
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(library_from_entity(writer.handle()).top_level, "armstack::JointState");
}

TEST_F(DyntypeTypeObject, FailuresAreErrors) {
  EXPECT_THROW((void)library_from_typeinfo(participant_.handle(), nullptr), Error);
  EXPECT_THROW((void)library_from_entity(participant_.handle()), Error);

  // A lookup that cannot find the type.
  dds_typeinfo_t* info = nullptr;
  ASSERT_EQ(dds_get_typeinfo(topic(&armstack_GoalStatus_desc, "dyntype/fail"), &info),
            DDS_RETCODE_OK);
  const DDS_XTypes_TypeIdentifier& top = xtypes_view(info).complete.typeid_with_size.type_id;
  try {
    (void)library_from_type_objects(top, [](const DDS_XTypes_TypeIdentifier&) { return nullptr; });
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no type object for complete "), std::string::npos)
        << e.what();
  }
  // A minimal identifier has no names.
  const DDS_XTypes_TypeIdentifier& minimal = xtypes_view(info).minimal.typeid_with_size.type_id;
  EXPECT_THROW((void)library_from_type_objects(minimal, {}), Error);
  (void)dds_free_typeinfo(info);

  // A union is outside the model: the error names it.
  DDS_XTypes_TypeObject union_obj;
  std::memset(&union_obj, 0, sizeof union_obj);
  union_obj._d = DDS_XTypes_EK_COMPLETE;
  union_obj._u.complete._d = DDS_XTypes_TK_UNION;
  std::strcpy(union_obj._u.complete._u.union_type.header.detail.type_name, "m::U");
  DDS_XTypes_TypeIdentifier id;
  std::memset(&id, 0, sizeof id);
  id._d = DDS_XTypes_EK_COMPLETE;
  try {
    (void)library_from_type_objects(id,
                                    [&](const DDS_XTypes_TypeIdentifier&) { return &union_obj; });
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("union m::U is not supported"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace armstack::dyntype
