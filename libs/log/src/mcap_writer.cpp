#include "armstack/log/mcap_writer.hpp"

#include <algorithm>
#include <set>

#include "armstack/log/crc32.hpp"
#include "armstack/log/error.hpp"
#include "chunk.hpp"
#include "file_writer.hpp"

#ifndef ARMSTACK_LOG_VERSION
#define ARMSTACK_LOG_VERSION "unknown"
#endif

namespace armstack::log {

using detail::Bytes;

std::string default_library() {
  return std::string("armstack ") + ARMSTACK_LOG_VERSION;
}

struct McapWriter::Impl {
  std::string path;
  WriterOptions options;
  std::unique_ptr<detail::FileWriter> file;
  std::unique_ptr<detail::ZstdCompressor> zstd;
  std::unique_ptr<detail::Lz4Compressor> lz4;
  std::string failure;  // non-empty once a write failed

  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::set<std::uint16_t> schemas_written;  // in the data section (or the open chunk)
  std::set<std::uint16_t> channels_written;
  std::set<std::uint16_t> chunk_schemas;  // in the open chunk
  std::set<std::uint16_t> chunk_channels;

  Bytes chunk;  // uncompressed records of the open chunk
  std::map<std::uint16_t, detail::IndexEntries> chunk_index;
  std::uint64_t chunk_start_time = 0;
  std::uint64_t chunk_end_time = 0;
  bool chunk_has_messages = false;
  Bytes compressed;

  WriterStats stats;

  [[noreturn]] void usage(const std::string& where, const std::string& what) const {
    throw LogError(ErrorKind::usage,
                   "McapWriter::" + where + (path.empty() ? "" : " (" + path + ")") + ": " + what);
  }

  void check_usable(const char* where) const {
    if (!file) usage(where, "the writer is not open; call open() first");
    if (!failure.empty()) {
      usage(where, "an earlier write failed (" + failure +
                       "); the file keeps what reached the disk, run recover on it");
    }
  }

  // Runs a step that writes to the file; any error leaves the writer failed.
  template <class F>
  void writing(F&& step) {
    try {
      step();
    } catch (const std::exception& e) {
      failure = e.what();
      throw;
    }
  }

  void add_to_chunk(const Channel& channel) {
    const bool repeat = options.repeat_schemas_per_chunk;
    if (repeat ? chunk_channels.contains(channel.id) : channels_written.contains(channel.id))
      return;
    if (channel.schema_id != 0 && !(repeat ? chunk_schemas.contains(channel.schema_id)
                                           : schemas_written.contains(channel.schema_id))) {
      const Schema& schema = schemas.at(channel.schema_id);
      detail::append_schema(chunk, schema);
      chunk_schemas.insert(schema.id);
      schemas_written.insert(schema.id);
      file->note_schema(schema);
    }
    detail::append_channel(chunk, channel);
    chunk_channels.insert(channel.id);
    channels_written.insert(channel.id);
    file->note_channel(channel);
  }

  void make_compressor() {
    if (options.compression == Compression::zstd) zstd = std::make_unique<detail::ZstdCompressor>();
    if (options.compression == Compression::lz4) lz4 = std::make_unique<detail::Lz4Compressor>();
  }

  void flush() {
    if (chunk.empty()) return;
    detail::ChunkRecord k;
    k.message_start_time = chunk_has_messages ? chunk_start_time : 0;
    k.message_end_time = chunk_has_messages ? chunk_end_time : 0;
    k.uncompressed_size = chunk.size();
    k.uncompressed_crc = crc32(chunk);
    if (options.compression == Compression::zstd) {
      k.records = zstd->compress(chunk, options.zstd_level, compressed);
      k.compression = "zstd";
    } else if (options.compression == Compression::lz4) {
      k.records = lz4->compress(chunk, compressed);
      k.compression = "lz4";
    } else {
      k.records = chunk;
    }
    // Readers that search the index expect it ordered by log_time; the
    // stable sort keeps file order for equal times.
    for (auto& [id, entries] : chunk_index) {
      std::stable_sort(entries.begin(), entries.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
    }
    file->write_chunk(k, chunk_index, options.sync_chunks);
    ++stats.chunks;
    stats.uncompressed_bytes += chunk.size();
    stats.compressed_bytes += k.records.size();
    chunk.clear();
    chunk_index.clear();
    chunk_schemas.clear();
    chunk_channels.clear();
    chunk_has_messages = false;
    chunk_start_time = chunk_end_time = 0;
  }
};

McapWriter::McapWriter() : impl_(std::make_unique<Impl>()) {}

McapWriter::Impl& McapWriter::impl() {
  if (!impl_) {
    throw LogError(ErrorKind::usage, "McapWriter: used after being moved from; open() it again");
  }
  return *impl_;
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // destructors must not throw; close() explicitly to see errors
  }
}

McapWriter::McapWriter(McapWriter&&) noexcept = default;

McapWriter& McapWriter::operator=(McapWriter&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (...) {
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

std::string_view to_string(Compression compression) {
  switch (compression) {
    case Compression::none:
      return "none";
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
  }
  return "none";
}

std::optional<Compression> compression_named(std::string_view name) {
  for (const auto c : {Compression::none, Compression::zstd, Compression::lz4}) {
    if (name == to_string(c)) return c;
  }
  return std::nullopt;
}

namespace {

void validate_options(const WriterOptions& o, const std::string& path) {
  if (o.chunk_size == 0) {
    throw LogError(ErrorKind::usage, "McapWriter::open (" + path + "): chunk_size must be > 0");
  }
}

}  // namespace

void McapWriter::open(const std::string& path, const WriterOptions& options) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  close();
  validate_options(options, path);
  auto sink = detail::open_file_sink(path);
  *impl_ = Impl{};
  impl_->path = path;
  impl_->options = options;
  impl_->make_compressor();
  auto file = std::make_unique<detail::FileWriter>(std::move(sink));
  file->write_header({options.profile, options.library});
  impl_->file = std::move(file);
}

void McapWriter::open_memory(std::vector<std::byte>& out, const WriterOptions& options) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  close();
  validate_options(options, "<memory>");
  *impl_ = Impl{};
  impl_->path = "<memory>";
  impl_->options = options;
  impl_->make_compressor();
  auto file = std::make_unique<detail::FileWriter>(detail::make_memory_sink(out));
  file->write_header({options.profile, options.library});
  impl_->file = std::move(file);
}

bool McapWriter::is_open() const noexcept {
  return impl_ && impl_->file != nullptr;
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::span<const std::byte> data) {
  impl().check_usable("add_schema");
  Schema s;
  s.name = name;
  s.encoding = encoding;
  s.data.assign(data.begin(), data.end());
  for (const auto& [id, known] : impl().schemas) {
    if (known.name == s.name && known.encoding == s.encoding && known.data == s.data) return id;
  }
  if (impl().schemas.size() >= 65535) impl().usage("add_schema", "all 65535 schema ids are used");
  detail::check_u32_length(data.size(), "schema data");
  s.id = static_cast<std::uint16_t>(impl().schemas.size() + 1);
  const auto id = s.id;
  impl().schemas.emplace(id, std::move(s));
  return id;
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  return add_schema(name, encoding, detail::as_bytes(data));
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const StringMap& metadata) {
  impl().check_usable("add_channel");
  if (schema_id != 0 && !impl().schemas.contains(schema_id)) {
    impl().usage("add_channel", "schema id " + std::to_string(schema_id) +
                                    " was not returned by add_schema (use 0 for no schema)");
  }
  Channel c;
  c.schema_id = schema_id;
  c.topic = topic;
  c.message_encoding = message_encoding;
  c.metadata = metadata;
  for (const auto& [id, known] : impl().channels) {
    if (known.schema_id == c.schema_id && known.topic == c.topic &&
        known.message_encoding == c.message_encoding && known.metadata == c.metadata) {
      return id;
    }
  }
  if (impl().channels.size() >= 65535)
    impl().usage("add_channel", "all 65535 channel ids are used");
  c.id = static_cast<std::uint16_t>(impl().channels.size() + 1);
  const auto id = c.id;
  impl().channels.emplace(id, std::move(c));
  return id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence,
                               std::uint64_t log_time, std::uint64_t publish_time,
                               std::span<const std::byte> data) {
  Impl& m = impl();
  m.check_usable("write_message");
  const auto it = m.channels.find(channel_id);
  if (it == m.channels.end()) {
    m.usage("write_message",
            "channel id " + std::to_string(channel_id) + " was not returned by add_channel");
  }
  m.writing([&] {
    m.add_to_chunk(it->second);
    const std::uint64_t offset = m.chunk.size();
    detail::append_message(m.chunk, channel_id, sequence, log_time, publish_time, data);
    m.chunk_index[channel_id].emplace_back(log_time, offset);
    if (!m.chunk_has_messages) {
      m.chunk_start_time = m.chunk_end_time = log_time;
      m.chunk_has_messages = true;
    } else {
      m.chunk_start_time = std::min(m.chunk_start_time, log_time);
      m.chunk_end_time = std::max(m.chunk_end_time, log_time);
    }
    m.file->note_message(channel_id, log_time);
    ++m.stats.messages;
    if (m.chunk.size() >= m.options.chunk_size) m.flush();
  });
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence,
                               std::uint64_t log_time, std::uint64_t publish_time,
                               std::span<const std::uint8_t> data) {
  write_message(channel_id, sequence, log_time, publish_time, std::as_bytes(data));
}

void McapWriter::write_metadata(std::string_view name, const StringMap& metadata) {
  impl().check_usable("write_metadata");
  impl().writing([&] { impl().file->write_metadata({std::string(name), metadata}); });
}

void McapWriter::flush_chunk() {
  impl().check_usable("flush_chunk");
  impl().writing([&] { impl().flush(); });
}

void McapWriter::close() {
  if (!impl_ || !impl_->file) return;
  Impl& m = *impl_;
  if (!m.failure.empty()) {
    m.file->abandon();
    m.file.reset();
    return;
  }
  try {
    m.flush();
    // Schemas and channels no message used still belong in the data section
    // (the summary only repeats data section records).
    for (const auto& [id, channel] : m.channels) {
      if (m.channels_written.contains(id)) continue;
      if (channel.schema_id != 0 && !m.schemas_written.contains(channel.schema_id)) {
        m.file->write_schema(m.schemas.at(channel.schema_id));
        m.schemas_written.insert(channel.schema_id);
      }
      m.file->write_channel(channel);
      m.channels_written.insert(id);
    }
    for (const auto& [id, schema] : m.schemas) {
      if (!m.schemas_written.contains(id)) m.file->write_schema(schema);
    }
    m.file->finish(m.options.sync_chunks);
    m.stats.bytes_written = m.file->offset();
    m.file.reset();
  } catch (const std::exception& e) {
    m.failure = e.what();
    m.file->abandon();
    m.file.reset();
    throw;
  }
}

WriterStats McapWriter::stats() const {
  if (!impl_) return {};
  WriterStats s = impl_->stats;
  if (impl_->file) s.bytes_written = impl_->file->offset();
  s.buffered_bytes = impl_->chunk.size();
  return s;
}

const std::string& McapWriter::path() const noexcept {
  static const std::string empty;
  return impl_ && impl_->file ? impl_->path : empty;
}

}  // namespace armstack::log
