#pragma once
// Runs a callback as soon as a reader has data, on the thread that delivered
// it: Cyclone's receive thread for remote writers, the writer's own thread for
// writers in the same participant. A waitset wakes a second thread instead,
// which costs about 100 µs on a loaded machine against a listener's ~5 µs
// (see DESIGN.md), so latency-critical intake (goals, trajectories) uses this.
// Keep callbacks short: they hold up every other delivery on that thread.
#include <dds/dds.h>

#include <functional>
#include <string>

namespace armstack::dds {

class DataAvailableListener {
 public:
  using Callback = std::function<void()>;
  using ErrorHandler = std::function<void(const std::string&)>;

  // Installs the listener, then runs `callback` once for data that arrived
  // before it was installed. Exceptions from `callback` go to `on_error`
  // (default: standard error); they never reach Cyclone's thread.
  DataAvailableListener(dds_entity_t reader, Callback callback, ErrorHandler on_error = {});
  DataAvailableListener(const DataAvailableListener&) = delete;
  DataAvailableListener& operator=(const DataAvailableListener&) = delete;
  // Removes the listener; Cyclone waits for a callback in progress to return.
  ~DataAvailableListener();

 private:
  static void on_data_available(dds_entity_t reader, void* self);
  void invoke() noexcept;

  dds_entity_t reader_;
  Callback callback_;
  ErrorHandler on_error_;
};

}  // namespace armstack::dds
