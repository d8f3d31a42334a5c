#include "armstack/runtime/topics.hpp"

namespace armstack::runtime::topics {

std::string name(std::string_view robot, std::string_view leaf) {
  std::string n(robot);
  n += '/';
  n += leaf;
  return n;
}

}  // namespace armstack::runtime::topics
