#include "codec.hpp"

#include <limits>

#include "armstack/log/error.hpp"

namespace armstack::log {

const char* to_string(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::io:
      return "io";
    case ErrorKind::usage:
      return "usage";
    case ErrorKind::not_mcap:
      return "not_mcap";
    case ErrorKind::truncated:
      return "truncated";
    case ErrorKind::malformed:
      return "malformed";
    case ErrorKind::crc_mismatch:
      return "crc_mismatch";
    case ErrorKind::unsupported:
      return "unsupported";
  }
  return "unknown";
}

std::string opcode_name(std::uint8_t opcode) {
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::header:
      return "Header";
    case Opcode::footer:
      return "Footer";
    case Opcode::schema:
      return "Schema";
    case Opcode::channel:
      return "Channel";
    case Opcode::message:
      return "Message";
    case Opcode::chunk:
      return "Chunk";
    case Opcode::message_index:
      return "MessageIndex";
    case Opcode::chunk_index:
      return "ChunkIndex";
    case Opcode::attachment:
      return "Attachment";
    case Opcode::attachment_index:
      return "AttachmentIndex";
    case Opcode::statistics:
      return "Statistics";
    case Opcode::metadata:
      return "Metadata";
    case Opcode::metadata_index:
      return "MetadataIndex";
    case Opcode::summary_offset:
      return "SummaryOffset";
    case Opcode::data_end:
      return "DataEnd";
  }
  static const char* hex = "0123456789ABCDEF";
  std::string s = "unknown (opcode 0x";
  s += hex[opcode >> 4];
  s += hex[opcode & 15];
  s += ")";
  return s;
}

namespace detail {

void check_u32_length(std::size_t size, const char* what) {
  if (size > std::numeric_limits<std::uint32_t>::max()) {
    throw LogError(ErrorKind::usage, std::string("MCAP ") + what + " of " + std::to_string(size) +
                                         " bytes exceeds the format's 4 GiB limit (u32 length)");
  }
}

void put_string_map(Bytes& b, const StringMap& m) {
  std::size_t len = 0;
  for (const auto& [k, v] : m) len += 8 + k.size() + v.size();
  check_u32_length(len, "map");
  put_u32(b, static_cast<std::uint32_t>(len));
  for (const auto& [k, v] : m) {
    put_string(b, k);
    put_string(b, v);
  }
}

void put_u16_u64_map(Bytes& b, const std::map<std::uint16_t, std::uint64_t>& m) {
  put_u32(b, static_cast<std::uint32_t>(m.size() * 10));  // <= 65536 * 10 entries
  for (const auto& [k, v] : m) {
    put_u16(b, k);
    put_u64(b, v);
  }
}

StringMap Cursor::string_map(const char* field) {
  const std::uint32_t len = u32(field);
  const std::size_t base = pos_;
  Cursor inner(bytes(len, field));
  StringMap m;
  try {
    while (inner.remaining() > 0) {
      std::string k = inner.string(field);
      std::string v = inner.string(field);
      m.insert_or_assign(std::move(k), std::move(v));
    }
  } catch (ParseFailure& f) {
    f.pos += base;
    f.message += " (inside the map's " + std::to_string(len) + " bytes)";
    throw;
  }
  return m;
}

std::map<std::uint16_t, std::uint64_t> Cursor::u16_u64_map(const char* field) {
  const std::uint32_t len = u32(field);
  if (len % 10 != 0) {
    fail(std::string(field) + ": map byte length " + std::to_string(len) +
         " is not a multiple of 10 (u16 key + u64 value)");
  }
  auto raw = bytes(len, field);
  std::map<std::uint16_t, std::uint64_t> m;
  for (std::size_t i = 0; i < raw.size(); i += 10) {
    m.insert_or_assign(get_u16(raw.data() + i), get_u64(raw.data() + i + 2));
  }
  return m;
}

// ---- serialization ----------------------------------------------------------

void append_header(Bytes& b, const Header& h) {
  const auto at = begin_record(b, Opcode::header);
  put_string(b, h.profile);
  put_string(b, h.library);
  end_record(b, at);
}

void append_schema(Bytes& b, const Schema& s) {
  const auto at = begin_record(b, Opcode::schema);
  put_u16(b, s.id);
  put_string(b, s.name);
  put_string(b, s.encoding);
  put_prefixed_bytes(b, s.data);
  end_record(b, at);
}

void append_channel(Bytes& b, const Channel& c) {
  const auto at = begin_record(b, Opcode::channel);
  put_u16(b, c.id);
  put_u16(b, c.schema_id);
  put_string(b, c.topic);
  put_string(b, c.message_encoding);
  put_string_map(b, c.metadata);
  end_record(b, at);
}

void append_message(Bytes& b, std::uint16_t channel_id, std::uint32_t sequence,
                    std::uint64_t log_time, std::uint64_t publish_time,
                    std::span<const std::byte> data) {
  const auto at = begin_record(b, Opcode::message);
  put_u16(b, channel_id);
  put_u32(b, sequence);
  put_u64(b, log_time);
  put_u64(b, publish_time);
  put_raw(b, data);  // Bytes: the rest of the record, no length prefix
  end_record(b, at);
}

void append_chunk_head(Bytes& b, const ChunkRecord& c) {
  const auto at = begin_record(b, Opcode::chunk);
  put_u64(b, c.message_start_time);
  put_u64(b, c.message_end_time);
  put_u64(b, c.uncompressed_size);
  put_u32(b, c.uncompressed_crc);
  put_string(b, c.compression);
  put_u64(b, c.records.size());  // uint64 length-prefixed Bytes
  end_record(b, at);
  patch_u64(b, at, b.size() - at - 8 + c.records.size());  // the records follow
}

void append_message_index(Bytes& b, std::uint16_t channel_id, const IndexEntries& entries) {
  const auto at = begin_record(b, Opcode::message_index);
  put_u16(b, channel_id);
  check_u32_length(entries.size() * 16, "message index");
  put_u32(b, static_cast<std::uint32_t>(entries.size() * 16));  // Array: byte length
  for (const auto& [t, off] : entries) {
    put_u64(b, t);
    put_u64(b, off);
  }
  end_record(b, at);
}

void append_chunk_index(Bytes& b, const ChunkIndex& c) {
  const auto at = begin_record(b, Opcode::chunk_index);
  put_u64(b, c.message_start_time);
  put_u64(b, c.message_end_time);
  put_u64(b, c.chunk_start_offset);
  put_u64(b, c.chunk_length);
  put_u16_u64_map(b, c.message_index_offsets);
  put_u64(b, c.message_index_length);
  put_string(b, c.compression);
  put_u64(b, c.compressed_size);
  put_u64(b, c.uncompressed_size);
  end_record(b, at);
}

void append_statistics(Bytes& b, const Statistics& s) {
  const auto at = begin_record(b, Opcode::statistics);
  put_u64(b, s.message_count);
  put_u16(b, s.schema_count);
  put_u32(b, s.channel_count);
  put_u32(b, s.attachment_count);
  put_u32(b, s.metadata_count);
  put_u32(b, s.chunk_count);
  put_u64(b, s.message_start_time);
  put_u64(b, s.message_end_time);
  put_u16_u64_map(b, s.channel_message_counts);
  end_record(b, at);
}

void append_metadata(Bytes& b, const Metadata& m) {
  const auto at = begin_record(b, Opcode::metadata);
  put_string(b, m.name);
  put_string_map(b, m.metadata);
  end_record(b, at);
}

void append_metadata_index(Bytes& b, const MetadataIndex& m) {
  const auto at = begin_record(b, Opcode::metadata_index);
  put_u64(b, m.offset);
  put_u64(b, m.length);
  put_string(b, m.name);
  end_record(b, at);
}

void append_summary_offset(Bytes& b, const SummaryOffsetRecord& s) {
  const auto at = begin_record(b, Opcode::summary_offset);
  put_u8(b, s.group_opcode);
  put_u64(b, s.group_start);
  put_u64(b, s.group_length);
  end_record(b, at);
}

void append_data_end(Bytes& b, std::uint32_t data_section_crc) {
  const auto at = begin_record(b, Opcode::data_end);
  put_u32(b, data_section_crc);
  end_record(b, at);
}

void append_footer(Bytes& b, const Footer& f) {
  const auto at = begin_record(b, Opcode::footer);
  put_u64(b, f.summary_start);
  put_u64(b, f.summary_offset_start);
  put_u32(b, f.summary_crc);
  end_record(b, at);
}

// ---- parsing ----------------------------------------------------------------

Header parse_header(Cursor& c) {
  Header h;
  h.profile = c.string("profile");
  h.library = c.string("library");
  return h;
}

Schema parse_schema(Cursor& c) {
  Schema s;
  s.id = c.u16("id");
  s.name = c.string("name");
  s.encoding = c.string("encoding");
  auto data = c.prefixed_bytes("data");
  s.data.assign(data.begin(), data.end());
  return s;
}

Channel parse_channel(Cursor& c) {
  Channel ch;
  ch.id = c.u16("id");
  ch.schema_id = c.u16("schema_id");
  ch.topic = c.string("topic");
  ch.message_encoding = c.string("message_encoding");
  ch.metadata = c.string_map("metadata");
  return ch;
}

MessageRecord parse_message(Cursor& c) {
  MessageRecord m;
  m.channel_id = c.u16("channel_id");
  m.sequence = c.u32("sequence");
  m.log_time = c.u64("log_time");
  m.publish_time = c.u64("publish_time");
  m.data = c.rest();
  return m;
}

ChunkRecord parse_chunk(Cursor& c) {
  ChunkRecord k;
  k.message_start_time = c.u64("message_start_time");
  k.message_end_time = c.u64("message_end_time");
  k.uncompressed_size = c.u64("uncompressed_size");
  k.uncompressed_crc = c.u32("uncompressed_crc");
  k.compression = c.string("compression");
  const std::uint64_t n = c.u64("records length");
  k.records = c.bytes(n, "records");
  return k;
}

MessageIndexRecord parse_message_index(Cursor& c) {
  MessageIndexRecord r;
  r.channel_id = c.u16("channel_id");
  const std::uint32_t len = c.u32("records byte length");
  if (len % 16 != 0) {
    c.fail("records: array byte length " + std::to_string(len) +
           " is not a multiple of 16 (u64 log_time + u64 offset)");
  }
  auto raw = c.bytes(len, "records");
  r.entries.reserve(raw.size() / 16);
  for (std::size_t i = 0; i < raw.size(); i += 16) {
    r.entries.emplace_back(get_u64(raw.data() + i), get_u64(raw.data() + i + 8));
  }
  return r;
}

ChunkIndex parse_chunk_index(Cursor& c) {
  ChunkIndex k;
  k.message_start_time = c.u64("message_start_time");
  k.message_end_time = c.u64("message_end_time");
  k.chunk_start_offset = c.u64("chunk_start_offset");
  k.chunk_length = c.u64("chunk_length");
  k.message_index_offsets = c.u16_u64_map("message_index_offsets");
  k.message_index_length = c.u64("message_index_length");
  k.compression = c.string("compression");
  k.compressed_size = c.u64("compressed_size");
  k.uncompressed_size = c.u64("uncompressed_size");
  return k;
}

Statistics parse_statistics(Cursor& c) {
  Statistics s;
  s.message_count = c.u64("message_count");
  s.schema_count = c.u16("schema_count");
  s.channel_count = c.u32("channel_count");
  s.attachment_count = c.u32("attachment_count");
  s.metadata_count = c.u32("metadata_count");
  s.chunk_count = c.u32("chunk_count");
  s.message_start_time = c.u64("message_start_time");
  s.message_end_time = c.u64("message_end_time");
  s.channel_message_counts = c.u16_u64_map("channel_message_counts");
  return s;
}

Metadata parse_metadata(Cursor& c) {
  Metadata m;
  m.name = c.string("name");
  m.metadata = c.string_map("metadata");
  return m;
}

MetadataIndex parse_metadata_index(Cursor& c) {
  MetadataIndex m;
  m.offset = c.u64("offset");
  m.length = c.u64("length");
  m.name = c.string("name");
  return m;
}

Footer parse_footer(Cursor& c) {
  Footer f;
  f.summary_start = c.u64("summary_start");
  f.summary_offset_start = c.u64("summary_offset_start");
  f.summary_crc = c.u32("summary_crc");
  return f;
}

std::uint32_t parse_data_end(Cursor& c) {
  return c.u32("data_section_crc");
}

}  // namespace detail
}  // namespace armstack::log
