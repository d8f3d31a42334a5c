// The project's IDL is portable OMG IDL: eProsima's fastddsgen (Debian)
// compiles it, as Cyclone's idlc does for the build. OMG IDL compares
// identifiers ignoring case, and a struct's scope holds the names of the
// types its members use: `Stamp stamp;` once made fastddsgen refuse it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "armstack/testing/process.hpp"

namespace armstack {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(PortableIdl, FastddsgenCompilesIt) {
  if (::access("/usr/bin/fastddsgen", X_OK) != 0) {
    GTEST_SKIP() << "fastddsgen is not installed (scripts/setup installs it)";
  }
  char pattern[] = "/tmp/armstack-fastddsgen-XXXXXX";
  const fs::path out = ::mkdtemp(pattern);
  const auto r = testing::run_command({"/usr/bin/fastddsgen", "-replace", "-t", out.string(), "-d",
                                       out.string(), testing::source_path("idl/armstack.idl")},
                                      // No /tmp/hsperfdata_<user> left by its JVM.
                                      {{"JAVA_TOOL_OPTIONS", "-XX:-UsePerfData"}}, 120s);
  const bool generated =
      fs::exists(out / "armstack.h") && fs::exists(out / "armstackPubSubTypes.h");
  fs::remove_all(out);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(lower(r.out + r.err).find("error"), std::string::npos) << r.out << r.err;
  EXPECT_TRUE(generated) << r.out << r.err;
}

// The same rule checked without fastddsgen: no member is named like a type
// ignoring case, every struct is @final (XCDR1, which Fast DDS 2.9 reads),
// and keys are @key annotations (Fast DDS ignores #pragma keylist).
TEST(PortableIdl, NoCaseInsensitiveClashesEveryStructFinalKeysAnnotated) {
  std::ifstream in(testing::source_path("idl/armstack.idl"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string idl = text.str();
  std::set<std::string> types;
  const std::regex declaration(R"((struct|enum)\s+(\w+)\s*\{)");
  for (std::sregex_iterator it(idl.begin(), idl.end(), declaration), end; it != end; ++it) {
    types.insert(lower((*it)[2]));
  }
  ASSERT_GT(types.size(), 10u);
  const std::regex member(R"(^\s*(?:@key\s+)?[\w:<>, ]+\s+(\w+)\s*;)");
  std::istringstream lines(idl);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    const std::string code = line.substr(0, line.find("//"));
    if (std::regex_search(code, m, member)) {
      EXPECT_EQ(types.count(lower(m[1])), 0u)
          << "member '" << m[1] << "' is named like a type: " << line;
    }
    if (code.find("struct ") != std::string::npos) {
      EXPECT_NE(code.find("@final"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(idl.find("#pragma keylist"), std::string::npos);
  EXPECT_NE(idl.find("@key"), std::string::npos);
}

}  // namespace
}  // namespace armstack
