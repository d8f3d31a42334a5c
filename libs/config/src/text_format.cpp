#include "armstack/config/text_format.hpp"

#include <google/protobuf/io/tokenizer.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace armstack::config {

namespace {

class CollectFirstError : public google::protobuf::io::ErrorCollector {
 public:
  explicit CollectFirstError(std::string file) : file_(std::move(file)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    record(line, column, message);
  }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  [[nodiscard]] const std::string& first() const { return first_; }

 private:
  void record(int line, int column, const std::string& message) {
    if (!first_.empty()) return;
    // Protobuf counts from 0; editors count from 1.
    first_ =
        file_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  std::string file_;
  std::string first_;
};

const google::protobuf::FieldDescriptor* field_of(const google::protobuf::Message& message,
                                                  const std::string& field) {
  const auto* descriptor = message.GetDescriptor()->FindFieldByName(field);
  if (descriptor == nullptr) {
    throw std::logic_error("no field '" + field + "' in " + message.GetTypeName());
  }
  return descriptor;
}

}  // namespace

std::string SourceMap::where(const google::protobuf::Message& message, const std::string& field,
                             int index) const {
  if (tree_ != nullptr) {
    // protobuf aborts the process on an index that does not fit the field:
    // a repeated field needs one of its elements, a singular one -1.
    const auto* descriptor = field_of(message, field);
    if (descriptor->is_repeated()) {
      const int size = message.GetReflection()->FieldSize(message, descriptor);
      if (index < 0 || index >= size) return file_;
    } else {
      index = -1;
    }
    const auto location = tree_->GetLocation(descriptor, index);
    if (location.line >= 0) {
      return file_ + ":" + std::to_string(location.line + 1) + ":" +
             std::to_string(location.column + 1);
    }
  }
  return file_;
}

SourceMap SourceMap::nested(const google::protobuf::Message& message, const std::string& field,
                            int index) const {
  if (tree_ == nullptr) return {file_, nullptr};
  const auto* descriptor = field_of(message, field);
  if (descriptor->is_repeated()) {
    // As in where(): an index outside the field would abort in protobuf.
    const int size = message.GetReflection()->FieldSize(message, descriptor);
    if (index < 0 || index >= size) return {file_, nullptr};
  } else {
    index = -1;
  }
  return {file_, tree_->GetTreeForNested(descriptor, index)};
}

void parse_text(const std::string& text, const std::string& file,
                google::protobuf::Message& message,
                google::protobuf::TextFormat::ParseInfoTree* tree) {
  CollectFirstError errors(file);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  if (tree != nullptr) parser.WriteLocationsTo(tree);
  if (!parser.ParseFromString(text, &message)) {
    throw ConfigError(errors.first().empty() ? file + ": cannot parse as " + message.GetTypeName()
                                             : errors.first());
  }
}

std::string read_text_file(const std::filesystem::path& path) {
  // A device or a pipe named as a config (a reference in a deployment, a
  // typo) would be read without end; a config is a small text file.
  constexpr std::uintmax_t kMaxConfigBytes = 16u << 20;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw ConfigError(path.string() + ": not a regular file (give the path of a .pbtxt file)");
  }
  if (!ec && std::filesystem::is_regular_file(status) &&
      std::filesystem::file_size(path, ec) > kMaxConfigBytes) {
    throw ConfigError(path.string() + ": larger than 16 MiB, which no config is (wrong file?)");
  }
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path.string() + ": cannot open (does the file exist and is it readable?)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void parse_text_file(const std::filesystem::path& path, google::protobuf::Message& message,
                     google::protobuf::TextFormat::ParseInfoTree* tree) {
  parse_text(read_text_file(path), path.string(), message, tree);
}

}  // namespace armstack::config
