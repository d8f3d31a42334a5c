#include "armstack/security/documents.hpp"

#include <fnmatch.h>

#include <cctype>
#include <ctime>
#include <string_view>

namespace armstack::security {
namespace {

std::string xml_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string xml_unescape(std::string_view text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '&') {
      out += text[i];
      continue;
    }
    const size_t end = text.find(';', i);
    const std::string_view entity = text.substr(i, end == std::string_view::npos ? 1 : end - i + 1);
    if (entity == "&amp;")
      out += '&';
    else if (entity == "&lt;")
      out += '<';
    else if (entity == "&gt;")
      out += '>';
    else if (entity == "&quot;")
      out += '"';
    else if (entity == "&apos;")
      out += '\'';
    else {
      out += '&';
      continue;
    }
    i = end;
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// The contents of every <tag …>…</tag> (or <tag/>) directly or deeper inside
// `xml`, in order. Enough for the documents DDS-Security defines: no
// comments or CDATA inside the elements we read.
std::vector<std::string_view> elements(std::string_view xml, std::string_view tag) {
  std::vector<std::string_view> found;
  const std::string open = "<" + std::string(tag);
  const std::string close = "</" + std::string(tag) + ">";
  size_t pos = 0;
  while ((pos = xml.find(open, pos)) != std::string_view::npos) {
    const size_t after = pos + open.size();
    if (after >= xml.size() || (xml[after] != '>' && xml[after] != '/' &&
                                !std::isspace(static_cast<unsigned char>(xml[after])))) {
      pos = after;
      continue;
    }
    const size_t head_end = xml.find('>', after);
    if (head_end == std::string_view::npos) break;
    if (xml[head_end - 1] == '/') {  // <tag/>
      found.emplace_back();
      pos = head_end + 1;
      continue;
    }
    const size_t end = xml.find(close, head_end + 1);
    if (end == std::string_view::npos) throw Error("<" + std::string(tag) + "> is not closed");
    found.push_back(xml.substr(head_end + 1, end - head_end - 1));
    pos = end + close.size();
  }
  return found;
}

std::string text_of(std::string_view xml, std::string_view tag) {
  const auto found = elements(xml, tag);
  if (found.empty()) throw Error("no <" + std::string(tag) + ">");
  return xml_unescape(trim(found.front()));
}

Clock::time_point parse_xml_time(const std::string& text) {
  struct tm parts {};
  if (strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &parts) == nullptr) {
    throw Error("'" + text + "' is not a time of the form 2026-12-23T21:06:28");
  }
  return Clock::from_time_t(timegm(&parts));
}

void write_rules(std::string& out, const char* element, const std::vector<TopicRule>& rules) {
  for (const auto& rule : rules) {
    out += "        <" + std::string(element) + ">\n          <topics>\n";
    for (const auto& topic : rule.topics)
      out += "            <topic>" + xml_escape(topic) + "</topic>\n";
    out += "          </topics>\n          <partitions>\n";
    // The builtin plugin matches a rule without partitions to nothing: the
    // default partition must be named, as the empty string.
    if (rule.partitions.empty()) out += "            <partition></partition>\n";
    for (const auto& p : rule.partitions)
      out += "            <partition>" + xml_escape(p) + "</partition>\n";
    out += "          </partitions>\n        </" + std::string(element) + ">\n";
  }
}

std::vector<TopicRule> read_rules(std::string_view allow_rule, std::string_view element) {
  std::vector<TopicRule> rules;
  for (const auto body : elements(allow_rule, element)) {
    TopicRule rule;
    for (const auto t : elements(body, "topic")) rule.topics.push_back(xml_unescape(trim(t)));
    bool only_default = true;
    std::vector<std::string> partitions;
    for (const auto p : elements(body, "partition")) {
      partitions.push_back(xml_unescape(trim(p)));
      if (!partitions.back().empty()) only_default = false;
    }
    if (!only_default) rule.partitions = partitions;
    rules.push_back(std::move(rule));
  }
  return rules;
}

bool matches(const std::string& pattern, const std::string& name) {
  return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

}  // namespace

std::string describe(const TopicRule& rule) {
  std::string out;
  for (const auto& t : rule.topics) out += (out.empty() ? "" : ", ") + t;
  if (!rule.partitions.empty()) {
    out += " [";
    for (size_t i = 0; i < rule.partitions.size(); ++i) out += (i ? "," : "") + rule.partitions[i];
    out += "]";
  }
  return out;
}

bool Grant::allows(Access access, const std::string& topic,
                   const std::vector<std::string>& partitions) const {
  const std::vector<std::string> wanted =
      partitions.empty() ? std::vector<std::string>{""} : partitions;
  for (const auto& rule : access == Access::kPublish ? publish : subscribe) {
    bool topic_ok = false;
    for (const auto& t : rule.topics) topic_ok = topic_ok || matches(t, topic);
    if (!topic_ok) continue;
    const std::vector<std::string> covered =
        rule.partitions.empty() ? std::vector<std::string>{""} : rule.partitions;
    bool all = true;
    for (const auto& w : wanted) {
      bool one = false;
      for (const auto& c : covered) one = one || matches(c, w);
      all = all && one;
    }
    if (all) return true;
  }
  return false;
}

std::string governance_document(uint32_t domain) {
  const std::string id = std::to_string(domain);
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- armstack: written by `armstack security init`; signed by the permissions CA. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>)" +
         id + R"(</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string check_governance_document(const std::string& xml, uint32_t domain) {
  try {
    const auto rules = elements(xml, "domain_rule");
    if (rules.size() != 1)
      return "expected one <domain_rule>, found " + std::to_string(rules.size());
    const auto rule = rules.front();
    if (text_of(rule, "id") != std::to_string(domain)) {
      return "it governs domain " + text_of(rule, "id") + ", not domain " + std::to_string(domain);
    }
    const std::pair<const char*, const char*> expected[] = {
        {"allow_unauthenticated_participants", "false"},
        {"enable_join_access_control", "true"},
        {"discovery_protection_kind", "ENCRYPT"},
        {"liveliness_protection_kind", "ENCRYPT"},
        {"topic_expression", "*"},
        {"enable_read_access_control", "true"},
        {"enable_write_access_control", "true"},
        {"metadata_protection_kind", "SIGN"},
        {"data_protection_kind", "ENCRYPT"},
    };
    for (const auto& [tag, value] : expected) {
      const std::string actual = text_of(rule, tag);
      if (actual != value) return std::string("<") + tag + "> is " + actual + ", expected " + value;
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string permissions_document(const Grant& grant) {
  std::string out = R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- armstack: written by `armstack security init` from the services' topic table; signed by the permissions CA. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")" +
                    xml_escape(grant.identity) + R"(">
      <subject_name>)" +
                    xml_escape(grant.subject) + R"(</subject_name>
      <validity>
        <not_before>)" +
                    xml_time(grant.validity.not_before) + R"(</not_before>
        <not_after>)" +
                    xml_time(grant.validity.not_after) + R"(</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>)" + std::to_string(grant.domain) +
                    R"(</id>
        </domains>
)";
  write_rules(out, "publish", grant.publish);
  write_rules(out, "subscribe", grant.subscribe);
  out += R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return out;
}

Grant parse_permissions_document(const std::string& xml) {
  const auto grants = elements(xml, "grant");
  if (grants.size() != 1) {
    throw Error("expected one <grant>, found " + std::to_string(grants.size()));
  }
  const auto body = grants.front();
  Grant grant;
  grant.subject = text_of(body, "subject_name");
  const auto cn = grant.subject.find("CN=");
  if (cn != std::string::npos)
    grant.identity = grant.subject.substr(cn + 3, grant.subject.find(',', cn) - cn - 3);
  grant.validity.not_before = parse_xml_time(text_of(body, "not_before"));
  grant.validity.not_after = parse_xml_time(text_of(body, "not_after"));
  const auto allow = elements(body, "allow_rule");
  if (allow.size() != 1)
    throw Error("expected one <allow_rule>, found " + std::to_string(allow.size()));
  grant.domain = static_cast<uint32_t>(std::stoul(text_of(allow.front(), "id")));
  grant.publish = read_rules(allow.front(), "publish");
  grant.subscribe = read_rules(allow.front(), "subscribe");
  return grant;
}

}  // namespace armstack::security
