#include "file_writer.hpp"

#include <algorithm>
#include <limits>

#include "armstack/log/crc32.hpp"
#include "armstack/log/error.hpp"

namespace armstack::log::detail {

FileWriter::FileWriter(std::unique_ptr<Sink> sink)
    : sink_(std::move(sink)), data_crc_state_(kCrc32Init) {}

void FileWriter::emit(std::span<const std::byte> bytes) {
  sink_->write(bytes);
  data_crc_state_ = crc32_update(data_crc_state_, bytes);
  offset_ += bytes.size();
}

void FileWriter::write_header(const Header& header) {
  scratch_.assign(kMagic.begin(), kMagic.end());
  append_header(scratch_, header);
  emit(scratch_);
}

void FileWriter::write_schema(const Schema& schema) {
  scratch_.clear();
  append_schema(scratch_, schema);
  emit(scratch_);
  note_schema(schema);
}

void FileWriter::write_channel(const Channel& channel) {
  scratch_.clear();
  append_channel(scratch_, channel);
  emit(scratch_);
  note_channel(channel);
}

void FileWriter::write_message(const MessageRecord& m) {
  scratch_.clear();
  append_message(scratch_, m.channel_id, m.sequence, m.log_time, m.publish_time, m.data);
  emit(scratch_);
  note_message(m.channel_id, m.log_time);
}

void FileWriter::write_metadata(const Metadata& metadata) {
  if (metadata_indexes_.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw LogError(ErrorKind::usage, sink_->name() + ": too many metadata records (u32 count)");
  }
  scratch_.clear();
  append_metadata(scratch_, metadata);
  const std::uint64_t at = offset_;
  emit(scratch_);
  metadata_indexes_.push_back({at, scratch_.size(), metadata.name});
}

void FileWriter::write_chunk(const ChunkRecord& chunk,
                             const std::map<std::uint16_t, IndexEntries>& index, bool sync) {
  if (chunk_count_ >= std::numeric_limits<std::uint32_t>::max()) {
    throw LogError(ErrorKind::usage, sink_->name() + ": too many chunks (u32 count)");
  }
  ChunkIndex ci;
  ci.message_start_time = chunk.message_start_time;
  ci.message_end_time = chunk.message_end_time;
  ci.chunk_start_offset = offset_;
  scratch_.clear();
  append_chunk_head(scratch_, chunk);
  emit(scratch_);
  emit(chunk.records);
  ci.chunk_length = offset_ - ci.chunk_start_offset;
  scratch_.clear();
  for (const auto& [channel_id, entries] : index) {
    ci.message_index_offsets[channel_id] = offset_ + scratch_.size();
    append_message_index(scratch_, channel_id, entries);
  }
  ci.message_index_length = scratch_.size();
  ci.compression = chunk.compression;
  ci.compressed_size = chunk.records.size();
  ci.uncompressed_size = chunk.uncompressed_size;
  emit(scratch_);
  if (sync) sink_->sync();
  // Kept as the summary's bytes, not as ChunkIndex values: a chunk's index
  // is about a quarter of the size serialized (its per-channel map is a
  // node per channel in memory), and a long recording keeps one per chunk
  // until its file closes.
  append_chunk_index(chunk_index_records_, ci);
  ++chunk_count_;
}

void FileWriter::note_message(std::uint16_t channel_id, std::uint64_t log_time) {
  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time;
    stats_.message_end_time = log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
}

void FileWriter::finish(bool sync) {
  scratch_.clear();
  append_data_end(scratch_, crc32_final(data_crc_state_));
  emit(scratch_);

  // The summary, grouped by opcode as the specification requires, with one
  // SummaryOffset per group. Channels precede Statistics (required when
  // channel_message_counts is not empty).
  const std::uint64_t summary_start = offset_;
  Bytes s;
  std::vector<SummaryOffsetRecord> groups;
  const auto group = [&](Opcode op, const auto& append_all) {
    const std::size_t begin = s.size();
    append_all();
    if (s.size() > begin) {
      groups.push_back({static_cast<std::uint8_t>(op), summary_start + begin, s.size() - begin});
    }
  };
  group(Opcode::schema, [&] {
    for (const auto& [id, schema] : schemas_) append_schema(s, schema);
  });
  group(Opcode::channel, [&] {
    for (const auto& [id, channel] : channels_) append_channel(s, channel);
  });
  Statistics st = stats_;
  st.schema_count = static_cast<std::uint16_t>(schemas_.size());  // ids 1..65535
  st.channel_count = static_cast<std::uint32_t>(channels_.size());
  st.metadata_count = static_cast<std::uint32_t>(metadata_indexes_.size());
  st.chunk_count = chunk_count_;
  st.attachment_count = 0;
  group(Opcode::statistics, [&] { append_statistics(s, st); });
  group(Opcode::metadata_index, [&] {
    for (const auto& m : metadata_indexes_) append_metadata_index(s, m);
  });
  group(Opcode::chunk_index,
        [&] { s.insert(s.end(), chunk_index_records_.begin(), chunk_index_records_.end()); });
  const std::uint64_t summary_offset_start = summary_start + s.size();
  for (const auto& g : groups) append_summary_offset(s, g);
  append_footer(s, {summary_start, summary_offset_start, 0});
  // summary_crc covers the summary start through the Footer's
  // summary_offset_start field, i.e. everything but the CRC itself.
  const std::size_t crc_at = s.size() - 4;
  patch_u32(s, crc_at, crc32(std::span<const std::byte>(s).first(crc_at)));
  s.insert(s.end(), kMagic.begin(), kMagic.end());
  emit(s);
  if (sync) sink_->sync();
  sink_->close();
}

void FileWriter::abandon() noexcept {
  try {
    sink_->close();
  } catch (...) {  // the descriptor is released either way
  }
}

}  // namespace armstack::log::detail
