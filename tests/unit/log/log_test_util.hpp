#pragma once
// Helpers for the armstack::log tests: temporary directories, file bytes,
// deterministic sample recordings and a tiny independent MCAP byte builder
// (written from the specification, not from the library, so layout tests do
// not just compare the library with itself).

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/mcap_writer.hpp"

namespace armstack::log::testing {

using Bytes = std::vector<std::byte>;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "armstack_log_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline Bytes read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Bytes b(raw.size());
  std::memcpy(b.data(), raw.data(), raw.size());
  return b;
}

inline void write_file(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

struct Msg {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;
  std::uint64_t publish_time = 0;
  Bytes data;
  bool operator==(const Msg&) const = default;
};

inline Msg to_msg(const MessageView& m) {
  return {m.channel_id, m.sequence, m.log_time, m.publish_time,
          Bytes(m.data.begin(), m.data.end())};
}

inline std::vector<Msg> read_all(const McapReader& r) {
  std::vector<Msg> out;
  r.for_each_message([&](const MessageView& m) { out.push_back(to_msg(m)); });
  return out;
}

inline constexpr const char* kIdlA =
    "module demo { struct Pose { double x; double y; double z; }; };";
inline constexpr const char* kIdlB = "module demo { struct Status { long code; string text; }; };";

// A recording: `chunks` rounds of `per_chunk` messages, flush_chunk after
// each round (so at least `chunks` chunks), round-robin over 3 channels (2 schemas), payloads
// of 1..max_payload pseudo-random bytes (compressible: small alphabet).
struct Sample {
  Bytes bytes;
  std::vector<Msg> messages;
  std::vector<std::size_t> chunk_message_counts;  // messages per chunk, in file order
};

inline Sample make_sample(const WriterOptions& options, int chunks, int per_chunk,
                          std::size_t max_payload = 64, std::uint64_t seed = 1) {
  Sample s;
  McapWriter w;
  w.open_memory(s.bytes, options);
  const auto sa = w.add_schema("demo::Pose", "omgidl", std::string_view(kIdlA));
  const auto sb = w.add_schema("demo::Status", "omgidl", std::string_view(kIdlB));
  const std::uint16_t ch[3] = {
      w.add_channel(sa, "arm3r/pose", "cdr", {{"qos", "reliable"}}),
      w.add_channel(sb, "arm3r/status", "cdr"),
      w.add_channel(sa, "arm3r/goal", "cdr", {{"a", "1"}, {"b", "2"}}),
  };
  std::mt19937_64 rng(seed);
  std::uint64_t t = 1'000'000'000;
  std::uint32_t seq = 0;
  for (int c = 0; c < chunks; ++c) {
    for (int i = 0; i < per_chunk; ++i) {
      Msg m;
      m.channel_id = ch[seq % 3];
      m.sequence = seq++;
      t += 1000 + rng() % 5000;
      m.log_time = t;
      m.publish_time = t - 500;
      m.data.resize(1 + rng() % max_payload);
      for (auto& b : m.data) b = static_cast<std::byte>('a' + rng() % 4);
      // The chunk this message lands in (the writer may also end chunks
      // itself when they reach options.chunk_size).
      const std::size_t chunk = w.stats().chunks;
      w.write_message(m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
      s.messages.push_back(std::move(m));
      if (s.chunk_message_counts.size() <= chunk) s.chunk_message_counts.resize(chunk + 1);
      ++s.chunk_message_counts[chunk];
    }
    w.flush_chunk();
  }
  w.close();
  return s;
}

inline WriterOptions uncompressed() {
  WriterOptions o;
  o.compression = Compression::none;
  return o;
}

// Independent little-endian MCAP builder for hand-made files.
struct Raw {
  Bytes b;
  void u8(std::uint8_t v) { b.push_back(std::byte{v}); }
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    for (char c : s) u8(static_cast<std::uint8_t>(c));
  }
  void raw(const Bytes& x) { b.insert(b.end(), x.begin(), x.end()); }
  void magic() {
    for (int c : {0x89, int{'M'}, int{'C'}, int{'A'}, int{'P'}, int{'0'}, int{'\r'}, int{'\n'}}) {
      u8(static_cast<std::uint8_t>(c));
    }
  }
  void record(std::uint8_t op, const Raw& content) {
    u8(op);
    u64(content.b.size());
    raw(content.b);
  }
};

inline std::uint64_t le64(const Bytes& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | std::to_integer<std::uint64_t>(b[at + static_cast<std::size_t>(i)]);
  return v;
}
inline std::uint32_t le32(const Bytes& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | std::to_integer<std::uint32_t>(b[at + static_cast<std::size_t>(i)]);
  return v;
}
inline std::uint16_t le16(const Bytes& b, std::size_t at) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(b[at]) |
                                    (std::to_integer<unsigned>(b[at + 1]) << 8));
}

}  // namespace armstack::log::testing
