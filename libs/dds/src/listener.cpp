#include "armstack/dds/listener.hpp"

#include <cstdio>
#include <exception>

#include "armstack/dds/error.hpp"

namespace armstack::dds {

DataAvailableListener::DataAvailableListener(dds_entity_t reader, Callback callback,
                                             ErrorHandler on_error)
    : reader_(reader), callback_(std::move(callback)), on_error_(std::move(on_error)) {
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_data_available(listener, &DataAvailableListener::on_data_available);
  const dds_return_t rc = dds_set_listener(reader_, listener);
  dds_delete_listener(listener);  // the reader keeps its own copy
  check(rc, "set data-available listener");
  invoke();
}

DataAvailableListener::~DataAvailableListener() {
  (void)dds_set_listener(reader_, nullptr);
}

void DataAvailableListener::on_data_available(dds_entity_t /*reader*/, void* self) {
  static_cast<DataAvailableListener*>(self)->invoke();
}

void DataAvailableListener::invoke() noexcept {
  try {
    callback_();
  } catch (const std::exception& e) {
    if (on_error_) {
      try {
        on_error_(e.what());
        return;
      } catch (...) {
      }
    }
    std::fprintf(stderr, "data-available listener: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "data-available listener: unknown exception\n");
  }
}

}  // namespace armstack::dds
