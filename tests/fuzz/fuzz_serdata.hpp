#pragma once
// Cyclone 0.10 exports no getter for a compiled type's sertype, nor a call
// that serializes a sample: a sample written and taken back as serdata
// carries both. The seed maker and the service-handler target share it.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <chrono>
#include <string>
#include <thread>

#include "fuzz_support.hpp"

namespace armstack::fuzz {

// The first sample `reader` has, as serdata (the caller unrefs it); waits up
// to 5 s for one, then it is a bug of `target`.
inline ddsi_serdata* take_serdata(dds_entity_t reader, const char* target,
                                  const std::string& topic) {
  ddsi_serdata* taken[1] = {};
  dds_sample_info_t info[1];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (dds_takecdr(reader, taken, 1, info, DDS_ANY_STATE) != 1) {
    if (std::chrono::steady_clock::now() > deadline) bug(target, "nothing taken on " + topic);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return taken[0];
}

}  // namespace armstack::fuzz
