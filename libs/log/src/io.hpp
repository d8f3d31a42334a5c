#pragma once
// Byte sources (file via pread, or memory) and sinks (file descriptor via
// write, or memory). Internal to armstack::log.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace armstack::log::detail {

class Source {
 public:
  virtual ~Source() = default;
  virtual std::uint64_t size() const = 0;
  // Reads exactly out.size() bytes at `offset`; the caller keeps the range
  // inside size(). Throws LogError(io).
  virtual void read(std::uint64_t offset, std::span<std::byte> out) const = 0;
  const std::string& name() const { return name_; }

 protected:
  explicit Source(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};

// The size is fixed at open: a file still being written is read as it was.
std::unique_ptr<Source> open_file_source(const std::string& path);
std::unique_ptr<Source> make_memory_source(std::vector<std::byte> bytes, std::string name);
// A view of memory the caller keeps alive.
std::unique_ptr<Source> make_span_source(std::span<const std::byte> bytes, std::string name);

class Sink {
 public:
  virtual ~Sink() = default;
  // All of `data`, with one write() call for a file unless the kernel
  // returns short. Throws LogError(io).
  virtual void write(std::span<const std::byte> data) = 0;
  virtual void sync() {}
  virtual void close() {}
  const std::string& name() const { return name_; }

 protected:
  explicit Sink(std::string name) : name_(std::move(name)) {}

 private:
  std::string name_;
};

std::unique_ptr<Sink> open_file_sink(const std::string& path);  // create/truncate, 0644
std::unique_ptr<Sink> make_memory_sink(std::vector<std::byte>& out);

}  // namespace armstack::log::detail
