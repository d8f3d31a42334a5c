#pragma once
// FileWriter: the part of MCAP writing that McapWriter and recover share. It
// owns the sink, tracks the offset and the data section CRC, writes records
// (a finished chunk with its message indexes in one write), remembers what
// the summary needs, and writes DataEnd, summary and Footer in finish().
// Internal to armstack::log.

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "armstack/log/records.hpp"
#include "codec.hpp"
#include "io.hpp"
#include "wire.hpp"

namespace armstack::log::detail {

class FileWriter {
 public:
  explicit FileWriter(std::unique_ptr<Sink> sink);

  // Magic and Header, in one write.
  void write_header(const Header& header);
  // Top-level Schema/Channel/Message records.
  void write_schema(const Schema& schema);
  void write_channel(const Channel& channel);
  void write_message(const MessageRecord& message);
  void write_metadata(const Metadata& metadata);
  // A chunk record (records already compressed) followed by one message
  // index per channel in `index`, all in one write.
  void write_chunk(const ChunkRecord& chunk, const std::map<std::uint16_t, IndexEntries>& index,
                   bool sync);

  // What the summary lists. The writer calls these for every record it
  // emits, at top level or inside chunks.
  void note_schema(const Schema& schema) { schemas_.try_emplace(schema.id, schema); }
  void note_channel(const Channel& channel) { channels_.try_emplace(channel.id, channel); }
  void note_message(std::uint16_t channel_id, std::uint64_t log_time);

  // DataEnd, summary, summary offsets, Footer, magic; then sync (optional)
  // and close the sink.
  void finish(bool sync);
  // Closes the sink without writing anything more (after an error).
  void abandon() noexcept;

  std::uint64_t offset() const { return offset_; }
  std::uint64_t chunk_count() const { return chunk_count_; }
  const Statistics& statistics() const { return stats_; }

 private:
  void emit(std::span<const std::byte> bytes);

  std::unique_ptr<Sink> sink_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_state_;
  Bytes scratch_;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<MetadataIndex> metadata_indexes_;
  Bytes chunk_index_records_;  // the summary's ChunkIndex records, serialized
  std::uint32_t chunk_count_ = 0;
  Statistics stats_;
};

}  // namespace armstack::log::detail
