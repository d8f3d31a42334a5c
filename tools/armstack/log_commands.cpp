// armstack log info|echo|export|recover: reading MCAP recordings.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "armstack/log/error.hpp"
#include "armstack/log/mcap_reader.hpp"
#include "armstack/log/recover.hpp"
#include "commands.hpp"

namespace armstack::cli {
namespace {

// Bad input never escapes as an exception: one line naming the file and
// the offset (the text of LogError already does), exit code 1.
template <class Fn>
int guarded(const std::string& command, const std::string& file, Fn&& fn) {
  try {
    return fn();
  } catch (const log::LogError& e) {
    std::cerr << "armstack log " << command << ": " << e.what();
    if (e.has_offset() && std::string(e.what()).find("offset") == std::string::npos) {
      std::cerr << " (at offset " << e.offset() << ")";
    }
    if (e.kind() == log::ErrorKind::truncated) {
      std::cerr << "\nhint: run `armstack log recover " << file << "`";
    }
    std::cerr << "\n";
  } catch (const dyntype::Error& e) {
    std::cerr << "armstack log " << command << ": " << file << ": " << e.what() << "\n";
  }
  return kFailure;
}

const log::Channel* find_topic(const log::McapReader& reader, const std::string& topic) {
  for (const auto& [id, ch] : reader.channels()) {
    if (ch.topic == topic) return &ch;
  }
  return nullptr;
}

int no_topic(const log::McapReader& reader, const std::string& topic) {
  std::cerr << "armstack log: no topic '" << topic << "' in " << reader.path() << "; topics:";
  for (const auto& [id, ch] : reader.channels()) std::cerr << " " << ch.topic;
  std::cerr << "\n";
  return kFailure;
}

dyntype::Codec codec_for(const log::McapReader& reader, const log::Channel& ch) {
  const log::Schema* schema = reader.schema(ch.schema_id);
  if (schema == nullptr || schema->encoding != "omgidl") {
    throw dyntype::Error("topic " + ch.topic + " has no omgidl schema");
  }
  return dyntype::Codec(dyntype::parse_idl(schema->data_as_text(), {.top_level = schema->name}));
}

std::span<const uint8_t> bytes_of(const log::MessageView& m) {
  return {reinterpret_cast<const uint8_t*>(m.data.data()), m.data.size()};
}

std::string csv_field(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string out = "\"";
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// ---- info -------------------------------------------------------------------

int run_info(const std::string& file, bool json_out) {
  const log::McapReader reader(file);
  const auto& stats = reader.statistics();
  const double duration_s =
      stats.message_count > 1
          ? static_cast<double>(stats.message_end_time - stats.message_start_time) * 1e-9
          : 0.0;
  uint64_t compressed = 0, uncompressed = 0, min_chunk = 0, max_chunk = 0;
  for (const auto& c : reader.chunk_indexes()) {
    compressed += c.compressed_size;
    uncompressed += c.uncompressed_size;
    min_chunk = min_chunk == 0 ? c.compressed_size : std::min(min_chunk, c.compressed_size);
    max_chunk = std::max(max_chunk, c.compressed_size);
  }
  const double ratio =
      compressed > 0 ? static_cast<double>(uncompressed) / static_cast<double>(compressed) : 0.0;
  nlohmann::ordered_json j;
  j["file"] = file;
  j["size_bytes"] = reader.file_size();
  j["has_summary"] = reader.has_summary();
  j["library"] = reader.header().library;
  j["message_count"] = stats.message_count;
  j["start_time_ns"] = stats.message_start_time;
  j["end_time_ns"] = stats.message_end_time;
  j["duration_s"] = duration_s;
  j["chunk_count"] = reader.chunk_indexes().size();
  j["chunk_compressed_bytes"] = compressed;
  j["chunk_uncompressed_bytes"] = uncompressed;
  j["chunk_compressed_min_bytes"] = min_chunk;
  j["chunk_compressed_max_bytes"] = max_chunk;
  j["compression_ratio"] = ratio;
  nlohmann::ordered_json topics = nlohmann::ordered_json::array();
  for (const auto& [id, ch] : reader.channels()) {
    const log::Schema* schema = reader.schema(ch.schema_id);
    const auto it = stats.channel_message_counts.find(id);
    const uint64_t count = it != stats.channel_message_counts.end() ? it->second : 0;
    nlohmann::ordered_json t;
    t["topic"] = ch.topic;
    t["type"] = schema ? schema->name : "";
    t["message_count"] = count;
    t["rate_hz"] = duration_s > 0 ? static_cast<double>(count) / duration_s : 0.0;
    t["metadata"] = ch.metadata;
    topics.push_back(t);
  }
  j["topics"] = topics;
  nlohmann::ordered_json metadata = nlohmann::ordered_json::object();
  for (const auto& md : reader.metadata()) metadata[md.name] = md.metadata;
  j["metadata"] = metadata;
  nlohmann::ordered_json losses;
  if (metadata.contains("losses")) {
    const auto& l = metadata["losses"];
    for (const char* k : {"lost", "queue_dropped", "disk_errors"}) {
      const std::string key = std::string("total.") + k;
      losses[k] = l.contains(key) ? std::stoull(l[key].get<std::string>()) : 0;
    }
  }
  j["losses"] = losses.is_null() ? nlohmann::ordered_json() : losses;

  if (json_out) {
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << "file:        " << file << " (" << reader.file_size() << " bytes"
            << (reader.has_summary() ? "" : ", no summary: scanned") << ")\n";
  std::cout << "library:     " << reader.header().library << "\n";
  std::cout << "messages:    " << stats.message_count << "\n";
  std::cout << "duration:    " << duration_s << " s\n";
  std::cout << "chunks:      " << reader.chunk_indexes().size() << ", " << compressed
            << " B compressed (" << min_chunk << ".." << max_chunk << " B each), " << uncompressed
            << " B uncompressed, ratio " << ratio << "\n";
  if (losses.is_null()) {
    std::cout << "losses:      unknown (no losses record)\n";
  } else {
    std::cout << "losses:      lost " << losses["lost"] << ", queue drops "
              << losses["queue_dropped"] << ", disk errors " << losses["disk_errors"] << "\n";
  }
  std::cout << "topics:\n";
  for (const auto& t : topics) {
    std::ostringstream rate;
    rate.precision(4);
    rate << t["rate_hz"].get<double>();
    std::cout << "  " << t["topic"].get<std::string>() << "  " << t["type"].get<std::string>()
              << "  " << t["message_count"] << " msgs  " << rate.str() << " Hz\n";
  }
  if (metadata.contains("armstack")) {
    std::cout << "recording:\n";
    for (const auto& [k, v] : metadata["armstack"].items()) {
      // Whole config files are stored too: show their first line only.
      const std::string text = v.get<std::string>();
      const auto nl = text.find('\n');
      std::cout << "  " << k << ": " << text.substr(0, nl);
      if (nl != std::string::npos) {
        std::cout << " ... (" << std::count(text.begin(), text.end(), '\n') << " lines)";
      }
      std::cout << "\n";
    }
  }
  return kOk;
}

// ---- echo / export -----------------------------------------------------------

int run_echo(const std::string& file, const std::string& topic, bool json_out, uint64_t limit) {
  const log::McapReader reader(file);
  const log::Channel* ch = find_topic(reader, topic);
  if (ch == nullptr) return no_topic(reader, topic);
  const dyntype::Codec codec = codec_for(reader, *ch);
  uint64_t n = 0;
  int status = kOk;
  try {
    reader.for_each_message([&](const log::MessageView& m) {
      if (m.channel_id != ch->id || (limit > 0 && n >= limit)) return;
      ++n;
      const auto value = codec.to_json(bytes_of(m));
      if (json_out) {
        nlohmann::ordered_json line;
        line["topic"] = topic;
        line["log_time_ns"] = m.log_time;
        line["publish_time_ns"] = m.publish_time;
        line["sequence"] = m.sequence;
        line["data"] = value;
        std::cout << line.dump() << "\n";
      } else {
        std::cout << m.log_time << " " << topic << " #" << m.sequence << " " << value.dump()
                  << "\n";
      }
    });
  } catch (const dyntype::DecodeError& e) {
    std::cerr << "armstack log echo: message " << n << " of " << topic << ": " << e.what() << "\n";
    status = kFailure;
  }
  return status;
}

int run_export(const std::string& file, const std::string& topic, const std::string& out_path,
               bool force) {
  const log::McapReader reader(file);
  const log::Channel* ch = find_topic(reader, topic);
  if (ch == nullptr) return no_topic(reader, topic);
  const dyntype::Codec codec = codec_for(reader, *ch);
  // Two passes: sequences vary in length, so the header is the union of
  // every row's columns in order of first appearance.
  std::vector<std::string> columns;
  std::set<std::string> seen;
  reader.for_each_message([&](const log::MessageView& m) {
    if (m.channel_id != ch->id) return;
    for (const auto& c : codec.to_row(bytes_of(m)).columns) {
      if (seen.insert(c).second) columns.push_back(c);
    }
  });
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < columns.size(); ++i) index[columns[i]] = i;
  std::ofstream file_out;
  if (!out_path.empty()) {
    if (std::filesystem::exists(out_path) && !force) {
      std::cerr << "armstack log export: " << out_path
                << " exists; give --force to replace it, or another -o\n";
      return kFailure;
    }
    file_out.open(out_path);
    if (!file_out) {
      std::cerr << "armstack log export: cannot write " << out_path << "\n";
      return kFailure;
    }
  }
  std::ostream& out = out_path.empty() ? std::cout : file_out;
  out << "log_time_ns,publish_time_ns,sequence";
  for (const auto& c : columns) out << "," << csv_field(c);
  out << "\n";
  std::vector<std::string> values(columns.size());
  reader.for_each_message([&](const log::MessageView& m) {
    if (m.channel_id != ch->id) return;
    const dyntype::FlatRow row = codec.to_row(bytes_of(m));
    std::fill(values.begin(), values.end(), std::string());
    for (size_t i = 0; i < row.columns.size(); ++i) values[index[row.columns[i]]] = row.values[i];
    out << m.log_time << "," << m.publish_time << "," << m.sequence;
    for (const auto& v : values) out << "," << csv_field(v);
    out << "\n";
  });
  out.flush();
  if (!out) {
    std::cerr << "armstack log export: write failed\n";
    return kFailure;
  }
  return kOk;
}

// Never loses the user's file: the recovered copy is written beside the
// target first; in place, the original is kept as FILE.orig; a recovery that
// keeps no message replaces nothing.
int run_recover(const std::string& file, const std::string& out, bool force) {
  namespace fs = std::filesystem;
  const bool in_place = out.empty() || fs::weakly_canonical(out) == fs::weakly_canonical(file);
  const std::string target = in_place ? file : out;
  const std::string backup = file + ".orig";
  if (!in_place && fs::exists(out) && !force) {
    std::cerr << "armstack log recover: " << out
              << " exists; give --force to replace it, or another -o\n";
    return kFailure;
  }
  if (in_place && fs::exists(backup) && !force) {
    std::cerr << "armstack log recover: " << backup
              << " exists (an earlier recovery's original?); move it away or give --force to "
                 "replace it\n";
    return kFailure;
  }
  const std::string temporary = target + ".recovering";
  const auto report = log::recover(file, temporary);
  std::cout << report.describe();
  if (!report.describe().ends_with("\n")) std::cout << "\n";
  if (report.messages_kept == 0) {
    fs::remove(temporary);
    std::cerr << "armstack log recover: no message of " << file
              << " could be recovered; nothing written, " << file << " left as it was\n";
    return kFailure;
  }
  if (in_place) {
    fs::rename(file, backup);
    std::cout << "kept the original as " << backup << "\n";
  }
  fs::rename(temporary, target);
  std::cout << "wrote " << target << "\n";
  return kOk;
}

}  // namespace

Run add_log_command(CLI::App& app) {
  app.require_subcommand(1);
  struct Options {
    std::string file;
    std::string topic;
    std::string out;
    bool json = false;
    bool csv = false;
    bool force = false;
    uint64_t limit = 0;
  };
  auto o = std::make_shared<Options>();
  auto* info = app.add_subcommand("info", "topics, types, counts, rates, losses, chunks of a file");
  info->add_option("file", o->file, "MCAP file")->required();
  info->add_flag("--json", o->json, "one JSON object");
  auto* echo = app.add_subcommand("echo", "print a topic's messages, decoded");
  echo->add_option("file", o->file, "MCAP file")->required();
  echo->add_option("--topic", o->topic, "DDS topic name")->required();
  echo->add_flag("--json", o->json, "one JSON object per line");
  echo->add_option("--limit", o->limit, "at most N messages (0: all)");
  auto* exp = app.add_subcommand("export", "a topic as CSV (flattened fields)");
  exp->add_option("file", o->file, "MCAP file")->required();
  exp->add_option("--topic", o->topic, "DDS topic name")->required();
  exp->add_flag("--csv", o->csv, "CSV output (the only format)")->required();
  exp->add_option("-o,--output", o->out, "output file (default: stdout)");
  exp->add_flag("--force", o->force, "replace the output file if it exists");
  auto* rec = app.add_subcommand("recover", "rebuild summary and indexes of a damaged file");
  rec->add_option("file", o->file, "MCAP file")->required();
  rec->add_option("-o,--output", o->out,
                  "output file (default: FILE, in place, the original kept as FILE.orig)");
  rec->add_flag("--force", o->force, "replace an existing output file or FILE.orig");
  return [o, info, echo, exp, rec]() -> int {
    if (*info) return guarded("info", o->file, [&] { return run_info(o->file, o->json); });
    if (*echo) {
      return guarded("echo", o->file,
                     [&] { return run_echo(o->file, o->topic, o->json, o->limit); });
    }
    if (*exp)
      return guarded("export", o->file,
                     [&] { return run_export(o->file, o->topic, o->out, o->force); });
    if (*rec)
      return guarded("recover", o->file, [&] { return run_recover(o->file, o->out, o->force); });
    return kFailure;
  };
}

}  // namespace armstack::cli
