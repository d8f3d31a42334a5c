#pragma once
#include <stdexcept>
#include <string>

namespace armstack::config {

// The one exception type for bad configuration. Its message says where
// (file:line:col when known), what is wrong, and what to do.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace armstack::config
