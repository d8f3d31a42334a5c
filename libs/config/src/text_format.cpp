#include "armstack/config/text_format.hpp"

#include <google/protobuf/io/tokenizer.h>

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
    const auto location = tree_->GetLocation(field_of(message, field), index);
    if (location.line >= 0) {
      return file_ + ":" + std::to_string(location.line + 1) + ":" +
             std::to_string(location.column + 1);
    }
  }
  return file_;
}

SourceMap SourceMap::nested(const google::protobuf::Message& message, const std::string& field,
                            int index) const {
  const google::protobuf::TextFormat::ParseInfoTree* child =
      tree_ == nullptr ? nullptr : tree_->GetTreeForNested(field_of(message, field), index);
  return {file_, child};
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

void parse_text_file(const std::filesystem::path& path, google::protobuf::Message& message,
                     google::protobuf::TextFormat::ParseInfoTree* tree) {
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path.string() + ": cannot open (does the file exist and is it readable?)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  parse_text(text.str(), path.string(), message, tree);
}

}  // namespace armstack::config
