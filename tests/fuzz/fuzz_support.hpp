#pragma once
// What the fuzz targets share: the verdict on an unexpected exception, and
// the source tree (robot configs, the project's IDL) they read at start.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace armstack::fuzz {

// A broken invariant or an exception a caller is not told to expect: a bug.
[[noreturn]] inline void bug(const char* target, const std::string& what) {
  std::fprintf(stderr, "%s: bug: %s\n", target, what.c_str());
  std::abort();
}

inline std::filesystem::path source_dir() {
  return ARMSTACK_SOURCE_DIR;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bug("fuzz", "cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace armstack::fuzz
