#include "armstack/dds/listener.hpp"

#include <cstdio>
#include <exception>

#include "armstack/dds/error.hpp"

namespace armstack::dds {

DataAvailableListener::DataAvailableListener(dds_entity_t reader, Callback callback,
                                             ErrorHandler on_error,
                                             LivelinessCallback on_liveliness)
    : reader_(reader),
      callback_(std::move(callback)),
      on_error_(std::move(on_error)),
      on_liveliness_(std::move(on_liveliness)) {
  dds_listener_t* listener = dds_create_listener(this);
  dds_lset_data_available(listener, &DataAvailableListener::on_data_available);
  if (on_liveliness_) {
    dds_lset_liveliness_changed(listener, &DataAvailableListener::on_liveliness_changed);
  }
  const dds_return_t rc = dds_set_listener(reader_, listener);
  dds_delete_listener(listener);  // the reader keeps its own copy
  check(rc, "set data-available listener");
  if (on_liveliness_) {
    // Changes from before the listener accumulate into one status whose
    // last_publication_handle tells nothing of the others (seen: two writers
    // matched and one lost, reported as one "+1 alive, +1 not alive" of the
    // lost one). Reset it: from here each change comes on its own.
    dds_liveliness_changed_status_t pending{};
    (void)dds_get_liveliness_changed_status(reader_, &pending);
  }
  invoke();
}

DataAvailableListener::~DataAvailableListener() {
  (void)dds_set_listener(reader_, nullptr);
}

void DataAvailableListener::on_data_available(dds_entity_t /*reader*/, void* self) {
  static_cast<DataAvailableListener*>(self)->invoke();
}

void DataAvailableListener::on_liveliness_changed(dds_entity_t /*reader*/,
                                                  dds_liveliness_changed_status_t status,
                                                  void* self) {
  auto* me = static_cast<DataAvailableListener*>(self);
  me->guarded([&] { me->on_liveliness_(status); });
}

void DataAvailableListener::invoke() noexcept {
  guarded([this] { callback_(); });
}

template <class Fn>
void DataAvailableListener::guarded(Fn&& fn) noexcept {
  try {
    fn();
  } catch (const std::exception& e) {
    if (on_error_) {
      try {
        on_error_(e.what());
        return;
      } catch (...) {
      }
    }
    std::fprintf(stderr, "reader listener: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "reader listener: unknown exception\n");
  }
}

}  // namespace armstack::dds
