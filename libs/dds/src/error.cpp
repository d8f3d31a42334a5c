#include "armstack/dds/error.hpp"

namespace armstack::dds {

std::string_view to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::error:
      return "error";
    case ErrorKind::unsupported:
      return "unsupported";
    case ErrorKind::bad_parameter:
      return "bad parameter";
    case ErrorKind::precondition_not_met:
      return "precondition not met";
    case ErrorKind::out_of_resources:
      return "out of resources";
    case ErrorKind::not_enabled:
      return "not enabled";
    case ErrorKind::immutable_policy:
      return "immutable policy";
    case ErrorKind::inconsistent_policy:
      return "inconsistent policy";
    case ErrorKind::already_deleted:
      return "already deleted";
    case ErrorKind::timeout:
      return "timeout";
    case ErrorKind::no_data:
      return "no data";
    case ErrorKind::illegal_operation:
      return "illegal operation";
    case ErrorKind::not_allowed_by_security:
      return "not allowed by security";
    case ErrorKind::unknown:
      return "unknown error";
  }
  return "unknown error";
}

ErrorKind error_kind(dds_return_t code) {
  switch (code) {
    case DDS_RETCODE_ERROR:
      return ErrorKind::error;
    case DDS_RETCODE_UNSUPPORTED:
      return ErrorKind::unsupported;
    case DDS_RETCODE_BAD_PARAMETER:
      return ErrorKind::bad_parameter;
    case DDS_RETCODE_PRECONDITION_NOT_MET:
      return ErrorKind::precondition_not_met;
    case DDS_RETCODE_OUT_OF_RESOURCES:
      return ErrorKind::out_of_resources;
    case DDS_RETCODE_NOT_ENABLED:
      return ErrorKind::not_enabled;
    case DDS_RETCODE_IMMUTABLE_POLICY:
      return ErrorKind::immutable_policy;
    case DDS_RETCODE_INCONSISTENT_POLICY:
      return ErrorKind::inconsistent_policy;
    case DDS_RETCODE_ALREADY_DELETED:
      return ErrorKind::already_deleted;
    case DDS_RETCODE_TIMEOUT:
      return ErrorKind::timeout;
    case DDS_RETCODE_NO_DATA:
      return ErrorKind::no_data;
    case DDS_RETCODE_ILLEGAL_OPERATION:
      return ErrorKind::illegal_operation;
    case DDS_RETCODE_NOT_ALLOWED_BY_SECURITY:
      return ErrorKind::not_allowed_by_security;
    default:
      return ErrorKind::unknown;
  }
}

Error::Error(dds_return_t code, std::string_view what)
    : std::runtime_error(std::string(what) + ": " + std::string(to_string(error_kind(code))) +
                         " (" + dds_strretcode(code) + ")"),
      code_(code),
      kind_(error_kind(code)) {}

}  // namespace armstack::dds
