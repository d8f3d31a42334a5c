#pragma once
// Errors of the dynamic-type layer. Every message names where the problem is:
// the type, the IDL line:column, or the byte offset and field path.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace armstack::dyntype {

// A type the layer cannot model or use, an unknown name, a failed type lookup.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// IDL text that does not parse; what() is "LINE:COL: message".
class ParseError : public Error {
 public:
  ParseError(int line, int column, const std::string& message);
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] int column() const { return column_; }

 private:
  int line_;
  int column_;
};

// Serialized bytes that do not match the type. `offset` counts from the first
// byte of the sample (the encapsulation header is bytes 0..3); `path` is the
// field being read, in flattened-column form ("stamp.seq", "positions[3]"),
// empty for the sample itself.
class DecodeError : public Error {
 public:
  DecodeError(size_t offset, const std::string& path, const std::string& message);
  [[nodiscard]] size_t offset() const { return offset_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  size_t offset_;
  std::string path_;
};

}  // namespace armstack::dyntype
