#include "io.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "armstack/log/error.hpp"

namespace armstack::log::detail {
namespace {

[[noreturn]] void throw_errno(const std::string& what, const std::string& path) {
  const int e = errno;
  throw LogError(ErrorKind::io, path + ": " + what + " failed: " + std::strerror(e));
}

class FileSource final : public Source {
 public:
  FileSource(int fd, std::uint64_t size, std::string path)
      : Source(std::move(path)), fd_(fd), size_(size) {}
  ~FileSource() override { ::close(fd_); }
  std::uint64_t size() const override { return size_; }
  void read(std::uint64_t offset, std::span<std::byte> out) const override {
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t n =
          ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw_errno("read at offset " + std::to_string(offset + done), name());
      if (n == 0) {
        throw LogError(
            ErrorKind::io,
            name() + ": offset " + std::to_string(offset + done) + ": file shrank while being read",
            offset + done);
      }
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  int fd_;
  std::uint64_t size_;
};

class SpanSource final : public Source {
 public:
  SpanSource(std::span<const std::byte> bytes, std::string name)
      : Source(std::move(name)), bytes_(bytes) {}
  std::uint64_t size() const override { return bytes_.size(); }
  void read(std::uint64_t offset, std::span<std::byte> out) const override {
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + offset, out.size());
  }

 private:
  std::span<const std::byte> bytes_;
};

class MemorySource final : public Source {
 public:
  MemorySource(std::vector<std::byte> bytes, std::string name)
      : Source(std::move(name)), bytes_(std::move(bytes)) {}
  std::uint64_t size() const override { return bytes_.size(); }
  void read(std::uint64_t offset, std::span<std::byte> out) const override {
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + offset, out.size());
  }

 private:
  std::vector<std::byte> bytes_;
};

class FileSink final : public Sink {
 public:
  FileSink(int fd, std::string path) : Sink(std::move(path)), fd_(fd) {}
  ~FileSink() override {
    if (fd_ >= 0) ::close(fd_);
  }
  void write(std::span<const std::byte> data) override {
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw_errno("write", name());
      done += static_cast<std::size_t>(n);
    }
  }
  void sync() override {
    if (::fdatasync(fd_) != 0) throw_errno("fdatasync", name());
  }
  void close() override {
    if (fd_ < 0) return;
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) throw_errno("close", name());
  }

 private:
  int fd_;
};

class MemorySink final : public Sink {
 public:
  explicit MemorySink(std::vector<std::byte>& out) : Sink("<memory>"), out_(out) { out_.clear(); }
  void write(std::span<const std::byte> data) override {
    out_.insert(out_.end(), data.begin(), data.end());
  }

 private:
  std::vector<std::byte>& out_;
};

}  // namespace

std::unique_ptr<Source> open_file_source(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw_errno("open for reading", path);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    errno = e;
    throw_errno("fstat", path);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw LogError(ErrorKind::io, path + ": not a regular file");
  }
  return std::make_unique<FileSource>(fd, static_cast<std::uint64_t>(st.st_size), path);
}

std::unique_ptr<Source> make_memory_source(std::vector<std::byte> bytes, std::string name) {
  return std::make_unique<MemorySource>(std::move(bytes), std::move(name));
}

std::unique_ptr<Source> make_span_source(std::span<const std::byte> bytes, std::string name) {
  return std::make_unique<SpanSource>(bytes, std::move(name));
}

std::unique_ptr<Sink> open_file_sink(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw_errno("open for writing", path);
  return std::make_unique<FileSink>(fd, path);
}

std::unique_ptr<Sink> make_memory_sink(std::vector<std::byte>& out) {
  return std::make_unique<MemorySink>(out);
}

}  // namespace armstack::log::detail
