#include "armstack/log/mcap_reader.hpp"

#include <algorithm>
#include <queue>

#include "armstack/log/crc32.hpp"
#include "armstack/log/error.hpp"
#include "chunk.hpp"
#include "codec.hpp"
#include "io.hpp"
#include "wire.hpp"

namespace armstack::log {

using detail::Bytes;
using detail::Cursor;
using detail::fail_at;
using detail::hex32;
using detail::IndexEntries;
using detail::kRecordHeaderSize;
using detail::ParseFailure;

namespace {

constexpr std::uint8_t op(Opcode o) {
  return static_cast<std::uint8_t>(o);
}
constexpr std::uint64_t kStreamBlock = 1 << 20;

bool is_summary_only(std::uint8_t opcode) {
  return opcode == op(Opcode::chunk_index) || opcode == op(Opcode::attachment_index) ||
         opcode == op(Opcode::statistics) || opcode == op(Opcode::metadata_index) ||
         opcode == op(Opcode::summary_offset);
}

bool is_unknown(std::uint8_t opcode) {
  return opcode > op(Opcode::data_end);
}

// a + b <= limit without overflow.
bool fits(std::uint64_t a, std::uint64_t b, std::uint64_t limit) {
  return a <= limit && b <= limit - a;
}

std::string hex_bytes(std::span<const std::byte> b) {
  static const char* digits = "0123456789ABCDEF";
  std::string s;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (i != 0) s += ' ';
    const auto v = std::to_integer<unsigned>(b[i]);
    s += digits[v >> 4];
    s += digits[v & 15u];
  }
  return s;
}

struct RecordHeader {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::uint64_t content() const { return offset + kRecordHeaderSize; }
  std::uint64_t end() const { return offset + kRecordHeaderSize + length; }
};

void sort_entries(IndexEntries& e) {
  std::sort(e.begin(), e.end());
}

}  // namespace

struct McapReader::Impl {
  std::unique_ptr<detail::Source> src;
  ReaderOptions options;
  std::string name;
  std::uint64_t size = 0;
  Header header;
  std::uint64_t data_start = 0;
  bool has_footer = false;
  std::uint64_t footer_offset = 0;
  detail::Footer footer;
  bool has_summary = false;
  bool summary_has_stats = false;

  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  Statistics stats;
  std::vector<Metadata> metadata;
  std::vector<MetadataIndex> metadata_indexes;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<std::pair<std::uint64_t, detail::SummaryOffsetRecord>> summary_offsets;

  struct ScanResult {
    std::map<std::uint16_t, Schema> schemas;
    std::map<std::uint16_t, Channel> channels;
    std::vector<Metadata> metadata;
    std::vector<MetadataIndex> metadata_indexes;
    std::vector<ChunkIndex> chunk_indexes;
    Statistics stats;
    bool saw_data_end = false;
    std::uint32_t computed_crc = 0;
  };
  enum class Mode { messages, collect, verify };

  std::string hint() const {
    return has_footer ? "" : " The file has no Footer (writer killed?): run recover on it.";
  }

  void read(std::uint64_t offset, std::span<std::byte> out) const { src->read(offset, out); }
  void read_vec(std::uint64_t offset, std::uint64_t n, Bytes& out) const {
    out.resize(static_cast<std::size_t>(n));
    read(offset, out);
  }
  std::uint32_t crc_range(std::uint32_t state, std::uint64_t offset, std::uint64_t n) const {
    Bytes buf;
    while (n > 0) {
      const std::uint64_t k = std::min(n, kStreamBlock);
      read_vec(offset, k, buf);
      state = crc32_update(state, buf);
      offset += k;
      n -= k;
    }
    return state;
  }

  // Reads the opcode and length at `pos` and checks the record ends at or
  // before `limit` (`limit_what` names that boundary in errors).
  RecordHeader record_header(std::uint64_t pos, std::uint64_t limit, const char* limit_what) const {
    const bool eof = limit == size;
    if (limit - pos < kRecordHeaderSize) {
      fail_at(eof ? ErrorKind::truncated : ErrorKind::malformed, name, pos,
              "partial record header: " + std::to_string(limit - pos) + " bytes left before " +
                  limit_what + " at offset " + std::to_string(limit) +
                  ", a record needs 9 (opcode + u64 length)" +
                  (eof ? "; file truncated?" + hint() : std::string()));
    }
    std::array<std::byte, kRecordHeaderSize> raw{};
    read(pos, raw);
    RecordHeader h;
    h.opcode = std::to_integer<std::uint8_t>(raw[0]);
    h.offset = pos;
    h.length = detail::get_u64(raw.data() + 1);
    if (h.opcode == 0) {
      fail_at(ErrorKind::malformed, name, pos,
              "opcode 0x00 is not a record type (zero-filled or corrupted bytes?)." + hint());
    }
    const std::uint64_t room = limit - pos - kRecordHeaderSize;
    if (h.length > room) {
      fail_at(eof ? ErrorKind::truncated : ErrorKind::malformed, name, pos,
              opcode_name(h.opcode) + " record length " + std::to_string(h.length) +
                  " exceeds the " + std::to_string(room) + " bytes left before " + limit_what +
                  " at offset " + std::to_string(limit) +
                  (eof ? "; file truncated?" + hint() : std::string()));
    }
    return h;
  }

  void open_source(std::unique_ptr<detail::Source> source, const ReaderOptions& opts);
  void read_summary();
  void scan(Mode mode, const MessageCallback* callback, ScanResult& out) const;
  void verify_against_summary(const ScanResult& r) const;
};

// ---- open ---------------------------------------------------------------------

void McapReader::Impl::open_source(std::unique_ptr<detail::Source> source,
                                   const ReaderOptions& opts) {
  src = std::move(source);
  options = opts;
  name = src->name();
  size = src->size();
  if (size < kMagic.size()) {
    throw LogError(ErrorKind::not_mcap, name + ": not an MCAP file: it is " + std::to_string(size) +
                                            " bytes, shorter than the 8-byte MCAP magic");
  }
  std::array<std::byte, 8> magic{};
  read(0, magic);
  if (magic != kMagic) {
    if (std::equal(magic.begin(), magic.begin() + 5, kMagic.begin())) {
      fail_at(ErrorKind::unsupported, name, 5,
              "MCAP major version byte is " + hex_bytes(std::span(magic).subspan(5, 1)) +
                  ", this library reads version '0' (0x30)");
    }
    fail_at(ErrorKind::not_mcap, name, 0,
            "not an MCAP file: expected the magic 89 4D 43 41 50 30 0D 0A (\\x89MCAP0\\r\\n), "
            "found " +
                hex_bytes(magic));
  }

  // The Footer is only trusted when the file ends with magic and a Footer of
  // the fixed length right before it.
  const std::uint64_t tail = detail::kFooterRecordSize + kMagic.size();
  if (size >= kMagic.size() + tail) {
    std::array<std::byte, 8> end_magic{};
    read(size - 8, end_magic);
    if (end_magic == kMagic) {
      footer_offset = size - tail;
      std::array<std::byte, detail::kFooterRecordSize> raw{};
      read(footer_offset, raw);
      if (std::to_integer<std::uint8_t>(raw[0]) != op(Opcode::footer) ||
          detail::get_u64(raw.data() + 1) != detail::kFooterContentSize) {
        fail_at(ErrorKind::malformed, name, footer_offset,
                "the file ends with the MCAP magic but the 29 bytes before it are not a Footer "
                "record (expected opcode 0x02, length 20; found opcode " +
                    hex_bytes(std::span(raw).first(1)) + ", length " +
                    std::to_string(detail::get_u64(raw.data() + 1)) + ")");
      }
      Cursor c{std::span<const std::byte>(raw).subspan(kRecordHeaderSize)};
      footer = detail::parse_footer(c);
      has_footer = true;
    }
  }

  if (size == kMagic.size()) {
    fail_at(ErrorKind::truncated, name, 8,
            "the file ends right after the magic: the Header record is missing; file truncated");
  }
  const RecordHeader h = record_header(8, has_footer ? footer_offset : size,
                                       has_footer ? "the Footer" : "the end of the file");
  if (h.opcode != op(Opcode::header)) {
    fail_at(ErrorKind::malformed, name, 8,
            "expected a Header record (opcode 0x01) right after the magic, found " +
                opcode_name(h.opcode));
  }
  Bytes content;
  read_vec(h.content(), h.length, content);
  try {
    Cursor c(content);
    header = detail::parse_header(c);
  } catch (const ParseFailure& f) {
    detail::fail_parse(name, h.offset, h.opcode, f);
  }
  data_start = h.end();

  if (has_footer && footer.summary_start != 0) {
    read_summary();
  } else {
    ScanResult r;
    scan(Mode::collect, nullptr, r);
    schemas = std::move(r.schemas);
    channels = std::move(r.channels);
    metadata = std::move(r.metadata);
    metadata_indexes = std::move(r.metadata_indexes);
    chunk_indexes = std::move(r.chunk_indexes);
    stats = r.stats;
  }
}

void McapReader::Impl::read_summary() {
  const std::uint64_t start = footer.summary_start;
  if (start < data_start || start > footer_offset) {
    fail_at(ErrorKind::malformed, name, footer_offset,
            "Footer summary_start " + std::to_string(start) +
                " lies outside the file's records (expected " + std::to_string(data_start) + ".." +
                std::to_string(footer_offset) + ")");
  }
  const std::uint64_t offsets_start = footer.summary_offset_start;
  if (offsets_start != 0 && (offsets_start < start || offsets_start > footer_offset)) {
    fail_at(ErrorKind::malformed, name, footer_offset,
            "Footer summary_offset_start " + std::to_string(offsets_start) +
                " lies outside the summary (expected " + std::to_string(start) + ".." +
                std::to_string(footer_offset) + ")");
  }
  if (footer.summary_crc != 0) {
    // From the summary start through the Footer's summary_offset_start field.
    const std::uint64_t n = footer_offset + kRecordHeaderSize + 16 - start;
    const std::uint32_t crc = crc32_final(crc_range(kCrc32Init, start, n));
    if (crc != footer.summary_crc) {
      fail_at(ErrorKind::crc_mismatch, name, start,
              "summary CRC mismatch: the Footer says " + hex32(footer.summary_crc) + ", bytes " +
                  std::to_string(start) + ".." + std::to_string(start + n) + " give " + hex32(crc) +
                  "; the summary or Footer is corrupted (recover rebuilds them)");
    }
  }
  const std::uint64_t summary_end = offsets_start != 0 ? offsets_start : footer_offset;
  has_summary = true;

  Bytes content;
  std::uint64_t pos = start;
  while (pos < footer_offset) {
    const bool in_offsets = pos >= summary_end;
    const RecordHeader h = record_header(pos, in_offsets ? footer_offset : summary_end,
                                         in_offsets ? "the Footer" : "the summary offset section");
    const std::uint8_t o = h.opcode;
    const bool wanted = o == op(Opcode::schema) || o == op(Opcode::channel) ||
                        o == op(Opcode::chunk_index) || o == op(Opcode::metadata_index) ||
                        o == op(Opcode::statistics) || o == op(Opcode::summary_offset);
    if (!is_unknown(o) && o != op(Opcode::attachment_index) && !wanted) {
      fail_at(ErrorKind::malformed, name, pos,
              opcode_name(o) + " record is not allowed in the summary section");
    }
    if (in_offsets && o != op(Opcode::summary_offset) && !is_unknown(o)) {
      fail_at(ErrorKind::malformed, name, pos,
              opcode_name(o) + " record inside the summary offset section (starts at " +
                  std::to_string(summary_end) + ")");
    }
    if (wanted) {
      read_vec(h.content(), h.length, content);
      Cursor c(content);
      try {
        switch (static_cast<Opcode>(o)) {
          case Opcode::schema: {
            Schema s = detail::parse_schema(c);
            if (s.id != 0) schemas.try_emplace(s.id, std::move(s));  // id 0: ignore (spec)
            break;
          }
          case Opcode::channel: {
            Channel ch = detail::parse_channel(c);
            channels.try_emplace(ch.id, std::move(ch));
            break;
          }
          case Opcode::chunk_index: {
            ChunkIndex k = detail::parse_chunk_index(c);
            if (!fits(k.chunk_start_offset, k.chunk_length, start) ||
                k.chunk_start_offset < data_start) {
              fail_at(ErrorKind::malformed, name, pos,
                      "ChunkIndex points at bytes " + std::to_string(k.chunk_start_offset) + " + " +
                          std::to_string(k.chunk_length) + ", outside the data section " +
                          std::to_string(data_start) + ".." + std::to_string(start));
            }
            chunk_indexes.push_back(std::move(k));
            break;
          }
          case Opcode::metadata_index: {
            MetadataIndex m = detail::parse_metadata_index(c);
            if (!fits(m.offset, m.length, start) || m.offset < data_start ||
                m.length < kRecordHeaderSize) {
              fail_at(ErrorKind::malformed, name, pos,
                      "MetadataIndex '" + m.name + "' points at bytes " + std::to_string(m.offset) +
                          " + " + std::to_string(m.length) + ", outside the data section " +
                          std::to_string(data_start) + ".." + std::to_string(start));
            }
            metadata_indexes.push_back(std::move(m));
            break;
          }
          case Opcode::statistics:
            if (!summary_has_stats) stats = detail::parse_statistics(c);
            summary_has_stats = true;
            break;
          case Opcode::summary_offset: {
            detail::SummaryOffsetRecord s;
            s.group_opcode = c.u8("group_opcode");
            s.group_start = c.u64("group_start");
            s.group_length = c.u64("group_length");
            summary_offsets.emplace_back(pos, s);
            break;
          }
          default:
            break;
        }
      } catch (const ParseFailure& f) {
        detail::fail_parse(name, h.offset, o, f);
      }
    }
    pos = h.end();
  }

  for (const MetadataIndex& mi : metadata_indexes) {
    const RecordHeader h = record_header(mi.offset, start, "the summary section");
    if (h.opcode != op(Opcode::metadata) || kRecordHeaderSize + h.length != mi.length) {
      fail_at(ErrorKind::malformed, name, mi.offset,
              "MetadataIndex '" + mi.name + "' expects a Metadata record of " +
                  std::to_string(mi.length) + " bytes here, found " + opcode_name(h.opcode) +
                  " of " + std::to_string(kRecordHeaderSize + h.length) + " bytes");
    }
    read_vec(h.content(), h.length, content);
    try {
      Cursor c(content);
      metadata.push_back(detail::parse_metadata(c));
    } catch (const ParseFailure& f) {
      detail::fail_parse(name, h.offset, h.opcode, f);
    }
  }

  if (!summary_has_stats) {  // another writer's summary without Statistics
    ScanResult r;
    scan(Mode::collect, nullptr, r);
    stats = r.stats;
  }
}

// ---- the data section scan -------------------------------------------------------

void McapReader::Impl::scan(Mode mode, const MessageCallback* callback, ScanResult& r) const {
  const bool strict = mode == Mode::verify;
  const bool collect = mode != Mode::messages;
  std::uint64_t limit = has_footer ? footer_offset : size;
  if (mode == Mode::messages && has_summary) limit = footer.summary_start;
  const char* limit_what = limit == size                                    ? "the end of the file"
                           : (has_summary && limit == footer.summary_start) ? "the summary section"
                                                                            : "the Footer";

  std::uint32_t crc = kCrc32Init;
  if (strict) crc = crc_range(crc, 0, data_start);

  // The chunk whose MessageIndex records may follow.
  struct Pending {
    bool active = false;
    std::size_t chunk = 0;
    std::uint64_t offset = 0;
    std::map<std::uint16_t, IndexEntries> computed;
    std::map<std::uint16_t, IndexEntries> found;
  } pend;
  const auto close_run = [&] {
    if (!pend.active) return;
    pend.active = false;
    if (!strict || pend.found.empty()) return;  // no index at all is allowed
    for (auto& [id, entries] : pend.computed) {
      auto it = pend.found.find(id);
      if (it == pend.found.end()) {
        fail_at(ErrorKind::malformed, name, pend.offset,
                "the chunk has messages on channel " + std::to_string(id) +
                    " but no MessageIndex record for it follows");
      }
      sort_entries(entries);
      sort_entries(it->second);
      if (entries != it->second) {
        fail_at(ErrorKind::malformed, name, pend.offset,
                "the MessageIndex for channel " + std::to_string(id) + " (" +
                    std::to_string(it->second.size()) +
                    " entries) does not match the chunk's messages (" +
                    std::to_string(entries.size()) + ")");
      }
    }
    for (const auto& [id, entries] : pend.found) {
      if (!pend.computed.contains(id)) {
        fail_at(ErrorKind::malformed, name, pend.offset,
                "a MessageIndex for channel " + std::to_string(id) +
                    " follows the chunk, which has no messages on that channel");
      }
    }
  };

  const auto count_message = [&](std::uint16_t channel_id, std::uint64_t t) {
    Statistics& s = r.stats;
    if (s.message_count == 0) {
      s.message_start_time = s.message_end_time = t;
    } else {
      s.message_start_time = std::min(s.message_start_time, t);
      s.message_end_time = std::max(s.message_end_time, t);
    }
    ++s.message_count;
    ++s.channel_message_counts[channel_id];
  };

  // Schema/Channel records (top level or in a chunk); `where` prefixes errors.
  const auto add_schema = [&](Schema s, std::uint64_t offset, const std::string& where) {
    if (s.id == 0) {
      if (strict) fail_at(ErrorKind::malformed, name, offset, where + "Schema id 0 is invalid");
      return;  // the specification says to ignore it
    }
    const std::uint16_t id = s.id;
    auto [it, inserted] = r.schemas.try_emplace(id, std::move(s));  // no move if present
    if (!inserted && strict && !(it->second == s)) {
      fail_at(
          ErrorKind::malformed, name, offset,
          where + "Schema " + std::to_string(it->first) + " is redefined with different content");
    }
  };
  const auto add_channel = [&](Channel ch, std::uint64_t offset, const std::string& where) {
    if (strict && ch.schema_id != 0 && !r.schemas.contains(ch.schema_id)) {
      fail_at(ErrorKind::malformed, name, offset,
              where + "Channel " + std::to_string(ch.id) + " refers to schema " +
                  std::to_string(ch.schema_id) + ", which no earlier Schema record defines");
    }
    const std::uint16_t id = ch.id;
    auto [it, inserted] = r.channels.try_emplace(id, std::move(ch));  // no move if present
    if (!inserted && strict && !(it->second == ch)) {
      fail_at(
          ErrorKind::malformed, name, offset,
          where + "Channel " + std::to_string(it->first) + " is redefined with different content");
    }
  };
  const auto check_channel = [&](std::uint16_t id, std::uint64_t offset, const std::string& where) {
    if (strict && !r.channels.contains(id)) {
      fail_at(ErrorKind::malformed, name, offset,
              where + "Message on channel " + std::to_string(id) +
                  ", which no earlier Channel record defines");
    }
  };

  Bytes content;
  Bytes decoded;
  bool after_data_end = false;
  std::uint64_t pos = data_start;
  while (pos < limit) {
    const RecordHeader h = record_header(pos, limit, limit_what);
    const std::uint8_t o = h.opcode;
    if (o != op(Opcode::message_index)) close_run();
    const bool in_data = !after_data_end;

    bool need = false;
    switch (static_cast<Opcode>(o)) {
      case Opcode::message:
      case Opcode::chunk:
      case Opcode::data_end:
      case Opcode::footer:
        need = true;
        break;
      case Opcode::schema:
      case Opcode::channel:
      case Opcode::metadata:
      case Opcode::message_index:
        need = collect;
        break;
      default:
        break;
    }
    if (strict && in_data) need = true;
    if (need) read_vec(h.content(), h.length, content);
    if (strict && in_data && o != op(Opcode::data_end)) {
      std::array<std::byte, kRecordHeaderSize> raw{};
      read(h.offset, raw);
      crc = crc32_update(crc, raw);
      crc = crc32_update(crc, content);
    }

    const auto disallowed = [&](const char* why) {
      if (strict) fail_at(ErrorKind::malformed, name, h.offset, opcode_name(o) + " record " + why);
    };

    try {
      Cursor c(content);
      switch (static_cast<Opcode>(o)) {
        case Opcode::header:
          disallowed("after the first Header (only one is allowed)");
          break;
        case Opcode::footer:
          if (!fits(h.offset, detail::kFooterRecordSize + kMagic.size(), size)) {
            fail_at(ErrorKind::truncated, name, h.offset,
                    "Footer record without the closing magic after it: the file ends at " +
                        std::to_string(size) + "; file truncated?" + hint());
          }
          fail_at(ErrorKind::malformed, name, h.offset,
                  "Footer record, but the 8 bytes after it (offset " +
                      std::to_string(h.offset + detail::kFooterRecordSize) +
                      ") are not the closing magic that must end the file at " +
                      std::to_string(h.offset + detail::kFooterRecordSize + kMagic.size()) +
                      " (the file is " + std::to_string(size) + " bytes)");
        case Opcode::schema:
          if (!collect) break;
          if (after_data_end) {
            if (strict) {
              Schema s = detail::parse_schema(c);
              auto it = r.schemas.find(s.id);
              if (s.id != 0 && (it == r.schemas.end() || !(it->second == s))) {
                fail_at(ErrorKind::malformed, name, h.offset,
                        "Schema " + std::to_string(s.id) +
                            " after DataEnd differs from (or is missing in) the data section");
              }
            }
            break;
          }
          add_schema(detail::parse_schema(c), h.offset, "");
          break;
        case Opcode::channel:
          if (!collect) break;
          if (after_data_end) {
            if (strict) {
              Channel ch = detail::parse_channel(c);
              auto it = r.channels.find(ch.id);
              if (it == r.channels.end() || !(it->second == ch)) {
                fail_at(ErrorKind::malformed, name, h.offset,
                        "Channel " + std::to_string(ch.id) +
                            " after DataEnd differs from (or is missing in) the data section");
              }
            }
            break;
          }
          add_channel(detail::parse_channel(c), h.offset, "");
          break;
        case Opcode::message: {
          if (after_data_end) {
            disallowed("after DataEnd");
            break;
          }
          const detail::MessageRecord m = detail::parse_message(c);
          check_channel(m.channel_id, h.offset, "");
          if (collect) count_message(m.channel_id, m.log_time);
          if (callback != nullptr) {
            (*callback)(MessageView{m.channel_id, m.sequence, m.log_time, m.publish_time, m.data});
          }
          break;
        }
        case Opcode::chunk: {
          if (after_data_end) {
            disallowed("after DataEnd");
            break;
          }
          const detail::ChunkRecord k = detail::parse_chunk(c);
          detail::decode_chunk(k, h.offset, name, options.max_chunk_size,
                               options.check_crcs || strict, decoded);
          std::map<std::uint16_t, IndexEntries> computed;
          bool any = false;
          std::uint64_t t0 = 0;
          std::uint64_t t1 = 0;
          detail::for_each_chunk_record(
              decoded, h.offset, name, [&](std::uint8_t io, std::uint64_t at, Cursor& ic) {
                const auto where = [&] {
                  return "inside the chunk at offset " + std::to_string(h.offset) +
                         ", uncompressed byte " + std::to_string(at) + ": ";
                };
                switch (static_cast<Opcode>(io)) {
                  case Opcode::schema:
                    if (collect) add_schema(detail::parse_schema(ic), h.offset, where());
                    break;
                  case Opcode::channel:
                    if (collect) add_channel(detail::parse_channel(ic), h.offset, where());
                    break;
                  case Opcode::message: {
                    const detail::MessageRecord m = detail::parse_message(ic);
                    check_channel(m.channel_id, h.offset, where());
                    if (collect) {
                      count_message(m.channel_id, m.log_time);
                      computed[m.channel_id].emplace_back(m.log_time, at);
                      t0 = any ? std::min(t0, m.log_time) : m.log_time;
                      t1 = any ? std::max(t1, m.log_time) : m.log_time;
                      any = true;
                    }
                    if (callback != nullptr) {
                      (*callback)(MessageView{m.channel_id, m.sequence, m.log_time, m.publish_time,
                                              m.data});
                    }
                    break;
                  }
                  default:
                    if (!is_unknown(io)) {
                      fail_at(ErrorKind::malformed, name, h.offset,
                              where() + opcode_name(io) +
                                  " record is not allowed inside a chunk (only Schema, "
                                  "Channel, Message)");
                    }
                    break;  // unknown opcodes are skipped
                }
              });
          if (strict && (k.message_start_time != t0 || k.message_end_time != t1)) {
            fail_at(ErrorKind::malformed, name, h.offset,
                    "chunk message_start_time/end_time " + std::to_string(k.message_start_time) +
                        "/" + std::to_string(k.message_end_time) + " but its messages span " +
                        std::to_string(t0) + "/" + std::to_string(t1));
          }
          if (collect) {
            ChunkIndex ci;
            ci.message_start_time = k.message_start_time;
            ci.message_end_time = k.message_end_time;
            ci.chunk_start_offset = h.offset;
            ci.chunk_length = kRecordHeaderSize + h.length;
            ci.compression = k.compression;
            ci.compressed_size = k.records.size();
            ci.uncompressed_size = k.uncompressed_size;
            r.chunk_indexes.push_back(std::move(ci));
            ++r.stats.chunk_count;
            pend.active = true;
            pend.chunk = r.chunk_indexes.size() - 1;
            pend.offset = h.offset;
            pend.computed = std::move(computed);
            pend.found.clear();
          }
          break;
        }
        case Opcode::message_index: {
          if (after_data_end) {
            disallowed("after DataEnd");
            break;
          }
          if (!pend.active) {
            disallowed("that does not directly follow a Chunk");
            break;
          }
          if (!collect) break;
          detail::MessageIndexRecord mi = detail::parse_message_index(c);
          if (pend.found.contains(mi.channel_id)) {
            disallowed("repeats a channel already indexed for this chunk");
            break;
          }
          ChunkIndex& ci = r.chunk_indexes[pend.chunk];
          ci.message_index_offsets[mi.channel_id] = h.offset;
          ci.message_index_length += kRecordHeaderSize + h.length;
          pend.found[mi.channel_id] = std::move(mi.entries);
          break;
        }
        case Opcode::attachment:
          if (after_data_end) {
            disallowed("after DataEnd");
            break;
          }
          ++r.stats.attachment_count;  // attachments are not decoded
          break;
        case Opcode::metadata: {
          if (after_data_end) {
            disallowed("after DataEnd");
            break;
          }
          if (!collect) break;
          Metadata m = detail::parse_metadata(c);
          r.metadata_indexes.push_back({h.offset, kRecordHeaderSize + h.length, m.name});
          r.metadata.push_back(std::move(m));
          break;
        }
        case Opcode::data_end: {
          if (after_data_end) {
            disallowed("appears twice");
            break;
          }
          const std::uint32_t stored = detail::parse_data_end(c);
          r.saw_data_end = true;
          after_data_end = true;
          if (strict) {
            r.computed_crc = crc32_final(crc);
            if (stored != 0 && stored != r.computed_crc) {
              fail_at(ErrorKind::crc_mismatch, name, h.offset,
                      "data section CRC mismatch: DataEnd says " + hex32(stored) + ", bytes 0.." +
                          std::to_string(h.offset) + " give " + hex32(r.computed_crc) +
                          "; the data section is corrupted");
            }
            if (has_summary && h.end() != footer.summary_start) {
              fail_at(ErrorKind::malformed, name, h.offset,
                      "DataEnd ends at offset " + std::to_string(h.end()) +
                          " but the Footer's summary_start is " +
                          std::to_string(footer.summary_start));
            }
          }
          break;
        }
        default:
          if (is_summary_only(o) && in_data) disallowed("belongs in the summary section only");
          break;  // unknown opcodes are skipped
      }
    } catch (const ParseFailure& f) {
      detail::fail_parse(name, h.offset, o, f);
    }
    pos = h.end();
    if (mode == Mode::messages && after_data_end) break;
  }
  close_run();

  if (collect && !has_footer) {
    fail_at(ErrorKind::truncated, name, size,
            "the file ends after its last complete record without DataEnd, summary, Footer and "
            "closing magic (the writer did not close it: killed or crashed?); run recover to "
            "rebuild them");
  }
  if (strict && !r.saw_data_end) {
    fail_at(ErrorKind::malformed, name, limit,
            "no DataEnd record: the data section must end with one");
  }
  if (collect) {
    r.stats.schema_count =
        static_cast<std::uint16_t>(std::min<std::size_t>(r.schemas.size(), 65535));
    r.stats.channel_count = static_cast<std::uint32_t>(r.channels.size());
    r.stats.metadata_count = static_cast<std::uint32_t>(r.metadata.size());
  }
}

// ---- verify -----------------------------------------------------------------------

namespace {

template <class T>
void check_field(const std::string& name, std::uint64_t offset, const char* record,
                 const char* field, const T& summary, const T& data) {
  if (!(summary == data)) {
    if constexpr (std::is_integral_v<T>) {
      fail_at(ErrorKind::malformed, name, offset,
              std::string("summary ") + record + " " + field + " is " + std::to_string(summary) +
                  " but the data section gives " + std::to_string(data));
    } else {
      fail_at(ErrorKind::malformed, name, offset,
              std::string("summary ") + record + " " + field + " does not match the data section");
    }
  }
}

}  // namespace

void McapReader::Impl::verify_against_summary(const ScanResult& r) const {
  const std::uint64_t at = footer.summary_start;
  if (summary_has_stats) {
    const Statistics& s = stats;
    const Statistics& d = r.stats;
    check_field(name, at, "Statistics", "message_count", s.message_count, d.message_count);
    check_field(name, at, "Statistics", "schema_count", s.schema_count, d.schema_count);
    check_field(name, at, "Statistics", "channel_count", s.channel_count, d.channel_count);
    check_field(name, at, "Statistics", "attachment_count", s.attachment_count, d.attachment_count);
    check_field(name, at, "Statistics", "metadata_count", s.metadata_count, d.metadata_count);
    check_field(name, at, "Statistics", "chunk_count", s.chunk_count, d.chunk_count);
    check_field(name, at, "Statistics", "message_start_time", s.message_start_time,
                d.message_start_time);
    check_field(name, at, "Statistics", "message_end_time", s.message_end_time, d.message_end_time);
    if (!s.channel_message_counts.empty()) {  // empty = not available
      check_field(name, at, "Statistics", "channel_message_counts", s.channel_message_counts,
                  d.channel_message_counts);
      for (const auto& [id, n] : d.channel_message_counts) {
        if (!channels.contains(id)) {
          fail_at(ErrorKind::malformed, name, at,
                  "Statistics counts messages on channel " + std::to_string(id) +
                      " but the summary has no Channel record for it");
        }
      }
    }
  }
  if (chunk_indexes.size() != r.chunk_indexes.size()) {
    fail_at(ErrorKind::malformed, name, at,
            "the summary has " + std::to_string(chunk_indexes.size()) +
                " ChunkIndex records but the data section has " +
                std::to_string(r.chunk_indexes.size()) + " chunks");
  }
  for (std::size_t i = 0; i < chunk_indexes.size(); ++i) {
    const ChunkIndex& s = chunk_indexes[i];
    const ChunkIndex& d = r.chunk_indexes[i];
    const std::string rec = "ChunkIndex #" + std::to_string(i);
    const char* c = rec.c_str();
    check_field(name, at, c, "chunk_start_offset", s.chunk_start_offset, d.chunk_start_offset);
    check_field(name, at, c, "chunk_length", s.chunk_length, d.chunk_length);
    check_field(name, at, c, "message_start_time", s.message_start_time, d.message_start_time);
    check_field(name, at, c, "message_end_time", s.message_end_time, d.message_end_time);
    check_field(name, at, c, "compression", s.compression, d.compression);
    check_field(name, at, c, "compressed_size", s.compressed_size, d.compressed_size);
    check_field(name, at, c, "uncompressed_size", s.uncompressed_size, d.uncompressed_size);
    if (!s.message_index_offsets.empty()) {  // empty = no index
      check_field(name, at, c, "message_index_offsets", s.message_index_offsets,
                  d.message_index_offsets);
      check_field(name, at, c, "message_index_length", s.message_index_length,
                  d.message_index_length);
    }
    for (const auto& [id, off] : s.message_index_offsets) {
      if (!channels.contains(id)) {
        fail_at(ErrorKind::malformed, name, at,
                rec + " indexes channel " + std::to_string(id) +
                    " but the summary has no Channel record for it");
      }
    }
  }
  for (const auto& [id, s] : schemas) {
    auto it = r.schemas.find(id);
    if (it == r.schemas.end() || !(it->second == s)) {
      fail_at(ErrorKind::malformed, name, at,
              "summary Schema " + std::to_string(id) +
                  " differs from (or is missing in) the data section");
    }
  }
  for (const auto& [id, ch] : channels) {
    auto it = r.channels.find(id);
    if (it == r.channels.end() || !(it->second == ch)) {
      fail_at(ErrorKind::malformed, name, at,
              "summary Channel " + std::to_string(id) +
                  " differs from (or is missing in) the data section");
    }
    if (ch.schema_id != 0 && !schemas.contains(ch.schema_id)) {
      fail_at(ErrorKind::malformed, name, at,
              "summary Channel " + std::to_string(id) + " refers to schema " +
                  std::to_string(ch.schema_id) + ", which the summary does not hold");
    }
  }
  if (metadata_indexes != r.metadata_indexes) {
    fail_at(ErrorKind::malformed, name, at,
            "the summary's MetadataIndex records (" + std::to_string(metadata_indexes.size()) +
                ") do not match the data section's Metadata records (" +
                std::to_string(r.metadata_indexes.size()) + ")");
  }
  // Each SummaryOffset must cover exactly a run of records of its opcode.
  const std::uint64_t summary_end =
      footer.summary_offset_start != 0 ? footer.summary_offset_start : footer_offset;
  for (const auto& [rec_at, so] : summary_offsets) {
    if (so.group_start < footer.summary_start ||
        !fits(so.group_start, so.group_length, summary_end)) {
      fail_at(ErrorKind::malformed, name, rec_at,
              "SummaryOffset for " + opcode_name(so.group_opcode) +
                  " points outside the summary section");
    }
    std::uint64_t p = so.group_start;
    const std::uint64_t end = so.group_start + so.group_length;
    while (p < end) {
      const RecordHeader h = record_header(p, end, "the end of the SummaryOffset group");
      if (h.opcode != so.group_opcode) {
        fail_at(ErrorKind::malformed, name, rec_at,
                "SummaryOffset for " + opcode_name(so.group_opcode) + " covers a " +
                    opcode_name(h.opcode) + " record at offset " + std::to_string(p));
      }
      p = h.end();
    }
  }
}

// ---- McapReader ---------------------------------------------------------------------

McapReader::McapReader() = default;
McapReader::McapReader(const std::string& path, const ReaderOptions& options) {
  open(path, options);
}
McapReader::~McapReader() = default;
McapReader::McapReader(McapReader&&) noexcept = default;
McapReader& McapReader::operator=(McapReader&&) noexcept = default;

void McapReader::open(const std::string& path, const ReaderOptions& options) {
  impl_.reset();
  auto impl = std::make_unique<Impl>();
  impl->open_source(detail::open_file_source(path), options);
  impl_ = std::move(impl);
}

void McapReader::open_memory(std::vector<std::byte> bytes, const ReaderOptions& options,
                             const std::string& name) {
  impl_.reset();
  auto impl = std::make_unique<Impl>();
  impl->open_source(detail::make_memory_source(std::move(bytes), name), options);
  impl_ = std::move(impl);
}

bool McapReader::is_open() const noexcept {
  return impl_ != nullptr;
}

namespace {
[[noreturn]] void not_open() {
  throw LogError(ErrorKind::usage, "McapReader: not open; call open() first");
}
}  // namespace

#define ARMSTACK_LOG_REQUIRE_OPEN() \
  if (!impl_) not_open()

const std::string& McapReader::path() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->name;
}
std::uint64_t McapReader::file_size() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->size;
}
const Header& McapReader::header() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->header;
}
bool McapReader::has_summary() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->has_summary;
}
const std::map<std::uint16_t, Schema>& McapReader::schemas() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->schemas;
}
const std::map<std::uint16_t, Channel>& McapReader::channels() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->channels;
}
const Schema* McapReader::schema(std::uint16_t id) const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  auto it = impl_->schemas.find(id);
  return it == impl_->schemas.end() ? nullptr : &it->second;
}
const Channel* McapReader::channel(std::uint16_t id) const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  auto it = impl_->channels.find(id);
  return it == impl_->channels.end() ? nullptr : &it->second;
}
const Statistics& McapReader::statistics() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->stats;
}
const std::vector<Metadata>& McapReader::metadata() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->metadata;
}
const std::vector<MetadataIndex>& McapReader::metadata_indexes() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->metadata_indexes;
}
const std::vector<ChunkIndex>& McapReader::chunk_indexes() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  return impl_->chunk_indexes;
}

void McapReader::for_each_message(const MessageCallback& callback) const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  Impl::ScanResult r;
  impl_->scan(Impl::Mode::messages, &callback, r);
}

VerifyResult McapReader::verify() const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  Impl::ScanResult r;
  impl_->scan(Impl::Mode::verify, nullptr, r);
  if (impl_->has_summary) impl_->verify_against_summary(r);
  VerifyResult v;
  v.statistics = r.stats;
  v.data_section_crc = r.computed_crc;
  v.has_summary = impl_->has_summary;
  return v;
}

void McapReader::for_each_message_in_log_time_order(const MessageCallback& callback) const {
  ARMSTACK_LOG_REQUIRE_OPEN();
  const Impl& m = *impl_;
  // Segments: each chunk, and each top-level message, with its time range.
  struct Segment {
    std::uint64_t start_time;
    std::uint64_t offset;
    std::uint8_t opcode;
    std::uint64_t length;
  };
  std::vector<Segment> segments;
  const std::uint64_t limit = m.has_summary ? m.footer.summary_start : m.footer_offset;
  for (std::uint64_t pos = m.data_start; pos < limit;) {
    const RecordHeader h = m.record_header(pos, limit, "the end of the data section");
    if (h.opcode == op(Opcode::data_end)) break;
    if (h.opcode == op(Opcode::chunk) || h.opcode == op(Opcode::message)) {
      // log_time sits at content byte 0 (chunk start time) or 6 (message).
      const std::uint64_t at = h.opcode == op(Opcode::chunk) ? 0 : 6;
      std::uint64_t t = 0;
      if (h.length >= at + 8) {
        std::array<std::byte, 8> raw{};
        m.read(h.content() + at, raw);
        t = detail::get_u64(raw.data());
      }
      segments.push_back({t, h.offset, h.opcode, h.length});
    }
    pos = h.end();
  }
  std::stable_sort(segments.begin(), segments.end(),
                   [](const Segment& a, const Segment& b) { return a.start_time < b.start_time; });

  struct Loaded {
    Bytes raw;
    Bytes decoded;
    std::vector<detail::MessageRecord> messages;  // sorted by log_time, stable
    std::size_t next = 0;
    std::uint64_t offset = 0;
  };
  std::vector<std::unique_ptr<Loaded>> loaded;
  const auto load = [&](const Segment& s) -> std::unique_ptr<Loaded> {
    auto l = std::make_unique<Loaded>();
    l->offset = s.offset;
    m.read_vec(s.offset + kRecordHeaderSize, s.length, l->raw);
    try {
      Cursor c(l->raw);
      if (s.opcode == op(Opcode::message)) {
        l->messages.push_back(detail::parse_message(c));
      } else {
        const detail::ChunkRecord k = detail::parse_chunk(c);
        detail::decode_chunk(k, s.offset, m.name, m.options.max_chunk_size, m.options.check_crcs,
                             l->decoded);
        detail::for_each_chunk_record(l->decoded, s.offset, m.name,
                                      [&](std::uint8_t io, std::uint64_t, Cursor& ic) {
                                        if (io == op(Opcode::message)) {
                                          l->messages.push_back(detail::parse_message(ic));
                                        }
                                      });
      }
    } catch (const ParseFailure& f) {
      detail::fail_parse(m.name, s.offset, s.opcode, f);
    }
    std::stable_sort(l->messages.begin(), l->messages.end(),
                     [](const auto& a, const auto& b) { return a.log_time < b.log_time; });
    return l;
  };
  // Min-heap over (next log_time, segment file offset) of the loaded ones.
  using Key = std::tuple<std::uint64_t, std::uint64_t, std::size_t>;
  std::priority_queue<Key, std::vector<Key>, std::greater<>> heap;
  std::size_t next = 0;
  while (true) {
    while (next < segments.size() &&
           (heap.empty() || segments[next].start_time <= std::get<0>(heap.top()))) {
      auto l = load(segments[next++]);
      if (l->messages.empty()) continue;
      heap.emplace(l->messages.front().log_time, l->offset, loaded.size());
      loaded.push_back(std::move(l));
    }
    if (heap.empty()) break;
    const auto [t, off, idx] = heap.top();
    heap.pop();
    Loaded& l = *loaded[idx];
    const detail::MessageRecord& msg = l.messages[l.next++];
    callback(MessageView{msg.channel_id, msg.sequence, msg.log_time, msg.publish_time, msg.data});
    if (l.next < l.messages.size()) {
      heap.emplace(l.messages[l.next].log_time, off, idx);
    } else {
      loaded[idx].reset();  // done with this chunk: free it
    }
  }
}

}  // namespace armstack::log
