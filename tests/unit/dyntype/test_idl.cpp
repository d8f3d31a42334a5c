// The type model, IDL text out and back, and the parser's error messages.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "test_util.hpp"

namespace armstack::dyntype {
namespace {

using K = TypeRef::Kind;

TEST(DyntypeIdl, ParsesTheProjectIdl) {
  const TypeLibrary lib = parse_idl(testing::armstack_idl(), {"armstack::GoalStatus"});
  EXPECT_EQ(lib.top_level, "armstack::GoalStatus");
  EXPECT_EQ(lib.types().size(), 26u);

  const StructType& status = lib.top();
  EXPECT_EQ(status.extensibility, Extensibility::final_);
  std::vector<std::string> names;
  for (const auto& m : status.members) names.push_back(m.name);
  EXPECT_EQ(names, (std::vector<std::string>{"stamp", "goal_id", "state", "reason", "text", "stage",
                                             "progress", "trajectory_start_ns", "joint_mask"}));
  EXPECT_EQ(status.members[0].type, TypeRef::named("armstack::SampleStamp"));
  EXPECT_EQ(status.members[1].type, TypeRef::primitive(Primitive::uint64));
  EXPECT_EQ(status.members[2].type, TypeRef::named("armstack::GoalState"));
  EXPECT_EQ(status.members[4].type, TypeRef::string(160));
  EXPECT_EQ(status.members[5].type, TypeRef::string(32));
  EXPECT_EQ(status.members[6].type, TypeRef::primitive(Primitive::float64));

  const auto& reason = std::get<EnumType>(lib.at("armstack::ReasonCode"));
  ASSERT_EQ(reason.enumerators.size(), 12u);
  EXPECT_EQ(reason.enumerators[10].name, "REASON_INTERNAL");
  EXPECT_EQ(reason.enumerators[10].value, 10);
  EXPECT_EQ(reason.enumerators[11].name, "REASON_STAGE_LOST");
  EXPECT_EQ(reason.bit_bound, 32);

  const auto& health = std::get<StructType>(lib.at("armstack::ServiceHealth"));
  EXPECT_TRUE(health.members[1].key);  // service
  EXPECT_EQ(health.members[1].type, TypeRef::string(32));
  EXPECT_TRUE(health.members[2].key);  // instance
  EXPECT_FALSE(health.members[3].key);

  const auto& cart = std::get<StructType>(lib.at("armstack::CartesianTrajectory"));
  EXPECT_EQ(cart.members[5].type, TypeRef::sequence(TypeRef::primitive(Primitive::float64), 8));
  EXPECT_EQ(cart.members[6].type, TypeRef::sequence(TypeRef::named("armstack::CartesianPoint")));
  const auto& reply = std::get<StructType>(lib.at("armstack::IkReply"));
  EXPECT_EQ(reply.members.back().type,
            TypeRef::sequence(TypeRef::named("armstack::IkSolution"), 4));
}

TEST(DyntypeIdl, WritesFoxgloveStyleIdlThatParsesBackEqual) {
  const TypeLibrary lib = parse_idl(testing::armstack_idl(), {"armstack::ServiceHealth"});
  const std::string idl = to_idl(lib);
  EXPECT_NE(idl.find("module armstack {\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("  @final struct ServiceHealth {\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("    @key string<32> service;\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("    armstack::SampleStamp stamp;\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("    sequence<double, 8> start_joints;\n"), std::string::npos) << idl;
  EXPECT_NE(idl.find("  enum GoalState {\n    GOAL_ACCEPTED,\n"), std::string::npos) << idl;
  EXPECT_EQ(idl.find("::armstack"), std::string::npos) << "Foxglove has no leading ::";
  // One module block: every armstack type is in it, dependencies first.
  EXPECT_EQ(idl.find("module", 1), std::string::npos) << idl;
  EXPECT_LT(idl.find("struct SampleStamp"), idl.find("struct GoalStatus"));
  EXPECT_LT(idl.find("struct LoopStats"), idl.find("struct ServiceHealth"));
  EXPECT_LT(idl.find("enum ServiceState"), idl.find("struct ServiceHealth"));
  // The top-level struct comes last when nothing depends on it.
  EXPECT_GT(idl.find("struct ServiceHealth"), idl.find("struct IkReply"));

  const TypeLibrary back = parse_idl(idl, {"armstack::ServiceHealth"});
  EXPECT_EQ(back, lib);
  // Without a name the last struct of the text is the top level.
  EXPECT_EQ(parse_idl(idl).top_level, "armstack::ServiceHealth");
}

TEST(DyntypeIdl, ParsesTheRestOfTheSubset) {
  const std::string text = R"(
#include <something.idl>
#pragma keylist Foo id
/* block
   comment */ module outer {
  const uint32 N = 2 * (3 + 1);   // 8
  const int32 NEG = -N / 2;
  const double HALF = 0.5;
  const string<8> WORD = "a\"b" "c";
  const boolean YES = TRUE;
  const char LETTER = 'x';
  const uint64 BIG = 0xFFFFFFFFFFFFFFFF;
  typedef double Pose[3][4], Scalar;
  typedef sequence<unsigned short, N> Words;
  module inner { @bit_bound(16) enum E { A, @value(10) B, C }; };
  struct Base { long long id; };
  @mutable struct Mut { @key short k; };
  @extensibility(APPENDABLE) struct App { unsigned long long u; };
  struct Fwd;
  @topic @nested(FALSE) @final struct Derived : Base {
    @unit("m") @range(min = 0, max = 3) Pose pose;
    inner::E e, f[2];
    ::outer::Words w;
    sequence<sequence<float>> nested;
    sequence<double> several[2];
    string<N> text;
    sequence<Fwd> later;
    @key(FALSE) octet o;
  };
  struct Fwd { Scalar s; };
};
module outer { struct Again { outer::inner::E e; }; };
)";
  const TypeLibrary lib = parse_idl(text, {"outer::Derived"});
  const auto& d = lib.top();
  EXPECT_EQ(d.extensibility, Extensibility::final_);
  ASSERT_EQ(d.members.size(), 10u);
  EXPECT_EQ(d.members[0].name, "id");  // folded in from Base
  EXPECT_EQ(d.members[0].type, TypeRef::primitive(Primitive::int64));
  EXPECT_EQ(d.members[1].type, TypeRef::named("outer::Pose"));
  EXPECT_EQ(d.members[2].type, TypeRef::named("outer::inner::E"));
  EXPECT_EQ(d.members[3].type, TypeRef::array(TypeRef::named("outer::inner::E"), {2}));
  EXPECT_EQ(d.members[4].type, TypeRef::named("outer::Words"));
  EXPECT_EQ(d.members[5].type,
            TypeRef::sequence(TypeRef::sequence(TypeRef::primitive(Primitive::float32))));
  EXPECT_EQ(d.members[6].type,
            TypeRef::array(TypeRef::sequence(TypeRef::primitive(Primitive::float64)), {2}));
  EXPECT_EQ(d.members[7].type, TypeRef::string(8));
  EXPECT_EQ(d.members[8].type, TypeRef::sequence(TypeRef::named("outer::Fwd")));
  EXPECT_FALSE(d.members[9].key);

  EXPECT_EQ(std::get<AliasType>(lib.at("outer::Pose")).type,
            TypeRef::array(TypeRef::primitive(Primitive::float64), {3, 4}));
  EXPECT_EQ(std::get<AliasType>(lib.at("outer::Scalar")).type,
            TypeRef::primitive(Primitive::float64));
  EXPECT_EQ(std::get<AliasType>(lib.at("outer::Words")).type,
            TypeRef::sequence(TypeRef::primitive(Primitive::uint16), 8));
  const auto& e = std::get<EnumType>(lib.at("outer::inner::E"));
  EXPECT_EQ(e.bit_bound, 16);
  ASSERT_EQ(e.enumerators.size(), 3u);
  EXPECT_EQ(e.enumerators[1].value, 10);
  EXPECT_EQ(e.enumerators[2].value, 11);
  EXPECT_EQ(std::get<StructType>(lib.at("outer::Mut")).extensibility, Extensibility::mutable_);
  EXPECT_TRUE(std::get<StructType>(lib.at("outer::Mut")).members[0].key);
  EXPECT_EQ(std::get<StructType>(lib.at("outer::App")).extensibility, Extensibility::appendable);
  EXPECT_NE(lib.find("outer::Again"), nullptr);

  EXPECT_EQ(lib.find_constant("outer::N")->value, ConstantValue(uint64_t{8}));
  EXPECT_EQ(lib.find_constant("outer::NEG")->value, ConstantValue(int64_t{-4}));
  EXPECT_EQ(lib.find_constant("outer::HALF")->value, ConstantValue(0.5));
  EXPECT_EQ(lib.find_constant("outer::WORD")->value, ConstantValue(std::string("a\"bc")));
  EXPECT_EQ(lib.find_constant("outer::YES")->value, ConstantValue(true));
  EXPECT_EQ(lib.find_constant("outer::LETTER")->value, ConstantValue(int64_t{'x'}));
  EXPECT_EQ(lib.find_constant("outer::BIG")->value, ConstantValue(~uint64_t{0}));

  // Written out (modules reopened where the dependency order needs it) and
  // read back: the same library.
  const std::string idl = to_idl(lib);
  EXPECT_NE(idl.find("const uint32 N = 8;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("@value(10) B,"), std::string::npos) << idl;
  EXPECT_NE(idl.find("@bit_bound(16) enum E {"), std::string::npos) << idl;
  EXPECT_NE(idl.find("typedef double Pose[3][4];"), std::string::npos) << idl;
  EXPECT_NE(idl.find("sequence<double> several[2];"), std::string::npos) << idl;
  EXPECT_EQ(parse_idl(idl, {"outer::Derived"}), lib) << idl;
}

TEST(DyntypeIdl, DefaultExtensibilityIsAnOption) {
  const std::string text = "struct S { long x; };";
  EXPECT_EQ(parse_idl(text).top().extensibility, Extensibility::final_);
  ParseOptions options;
  options.default_extensibility = Extensibility::appendable;
  EXPECT_EQ(parse_idl(text, options).top().extensibility, Extensibility::appendable);
  EXPECT_EQ(parse_idl(text).top_level, "S");
  EXPECT_NE(to_idl(parse_idl(text)).find("@final struct S {\n  int32 x;\n};"), std::string::npos);
}

// Line, column and message of the ParseError `text` gives.
std::string parse_error(const std::string& text) {
  try {
    (void)parse_idl(text);
  } catch (const ParseError& e) {
    return std::to_string(e.line()) + ":" + std::to_string(e.column()) + " " + e.what();
  }
  return "no error";
}

TEST(DyntypeIdl, ErrorsNameLineColumnAndWhatWasExpected) {
  EXPECT_EQ(parse_error("module m {\n  struct S { long x }; };"),
            "2:21 2:21: expected ';' after the member, got '}'");
  EXPECT_EQ(parse_error("struct S {\n  Missing m;\n};"),
            "2:3 2:3: unknown type 'Missing' (types must be declared before use)");
  EXPECT_EQ(parse_error("union U switch (long) { case 1: long a; };"),
            "1:1 1:1: union is not supported");
  EXPECT_EQ(parse_error("struct S { long x; };\n/* open"), "2:1 2:1: unterminated /* comment");
  EXPECT_EQ(parse_error("struct S { long x; short x; };"),
            "1:26 1:26: struct S has two members named x");
  EXPECT_EQ(parse_error("enum E { A, B, };"), "1:16 1:16: expected an enumerator name, got '}'");
  EXPECT_EQ(parse_error("struct S { string<0> s; };"),
            "1:19 1:19: expected a string bound (a positive 32-bit integer)");
  EXPECT_EQ(parse_error("struct S { @optional long x; };"),
            "1:12 1:12: @optional members are not supported");
  EXPECT_EQ(parse_error("struct S { wstring w; };"), "1:12 1:12: wstring is not supported");
  EXPECT_EQ(parse_error("struct S { long x; };\nstruct S { long y; };"),
            "2:1 2:1: type S is defined twice");
  EXPECT_EQ(parse_error("struct S { long x; }"),
            "1:21 1:21: expected ';' after the definition, got the end of the text");
  EXPECT_EQ(parse_error("struct S {};"), "1:8 1:8: struct S has no members");
  EXPECT_EQ(parse_error("const uint8 C = 300;"), "1:17 1:17: value out of range for uint8");
  EXPECT_EQ(parse_error("struct S { long x$; };"), "1:18 1:18: unexpected character '$'");
  EXPECT_EQ(parse_error(""), "1:1 1:1: the text has no struct");
  EXPECT_EQ(parse_error("struct F;\nstruct S { sequence<F> f; };"),
            "2:29 2:29: struct F is declared but not defined");
  EXPECT_EQ(parse_error("struct S { long a[N]; };"), "1:19 1:19: unknown constant 'N'");
}

TEST(DyntypeModel, ValidatesAndOrders) {
  TypeLibrary lib;
  lib.top_level = "m::Top";
  lib.add(
      StructType{"m::Top",
                 Extensibility::final_,
                 {{"a", TypeRef::named("m::Alias"), false}, {"b", TypeRef::named("m::A"), true}}});
  lib.add(AliasType{"m::Alias", TypeRef::sequence(TypeRef::named("m::A"), 3)});
  lib.add(StructType{"m::A", Extensibility::appendable, {{"x", TypeRef::string(), false}}});
  EXPECT_NO_THROW(lib.validate());
  EXPECT_EQ(lib.dependency_order(), (std::vector<std::string>{"m::A", "m::Alias", "m::Top"}));
  EXPECT_EQ(lib.resolve(TypeRef::named("m::Alias")), TypeRef::sequence(TypeRef::named("m::A"), 3));
  EXPECT_THROW(lib.add(AliasType{"m::A", TypeRef::string()}), Error);

  TypeLibrary bad = lib;
  bad.add(StructType{"m::Loop", Extensibility::final_, {{"me", TypeRef::named("m::Loop"), false}}});
  EXPECT_THROW(bad.validate(), Error);
  TypeLibrary unknown;
  unknown.top_level = "T";
  unknown.add(StructType{"T", Extensibility::final_, {{"x", TypeRef::named("Nope"), false}}});
  try {
    unknown.validate();
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "T.x uses unknown type Nope");
  }
  // Recursion through a sequence is a valid type, but IDL without forward
  // declarations cannot say it.
  TypeLibrary tree;
  tree.top_level = "Node";
  tree.add(StructType{
      "Node", Extensibility::final_, {{"kids", TypeRef::sequence(TypeRef::named("Node")), false}}});
  EXPECT_NO_THROW(tree.validate());
  EXPECT_THROW((void)to_idl(tree), Error);

  EXPECT_EQ(TypeRef::array(TypeRef::array(TypeRef::primitive(Primitive::int8), {4}), {2, 3}),
            TypeRef::array(TypeRef::primitive(Primitive::int8), {2, 3, 4}));
  EXPECT_EQ(TypeRef::array(TypeRef::primitive(Primitive::int8), {2, 3}).to_string(), "int8[2][3]");
}

}  // namespace
}  // namespace armstack::dyntype
