#include "armstack/dyntype/error.hpp"

#include <string>

namespace armstack::dyntype {

ParseError::ParseError(int line, int column, const std::string& message)
    : Error(std::to_string(line) + ":" + std::to_string(column) + ": " + message),
      line_(line),
      column_(column) {}

DecodeError::DecodeError(size_t offset, const std::string& path, const std::string& message)
    : Error("offset " + std::to_string(offset) + (path.empty() ? "" : " (" + path + ")") + ": " +
            message),
      offset_(offset),
      path_(path) {}

}  // namespace armstack::dyntype
