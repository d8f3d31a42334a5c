// The CDR decoder and encoder (libs/dyntype) on any bytes, for every topic
// type of the project's IDL: the first byte picks the type, the rest is a
// serialized sample (encapsulation header first). A sample is rejected with
// a DecodeError/Error, or it decodes, re-encodes in its own representation
// and decodes again to the same JSON; flattening to CSV agrees with it.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "armstack/dyntype/cdr.hpp"
#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "fuzz_support.hpp"

namespace {

namespace dt = armstack::dyntype;

const std::vector<dt::Codec>& codecs() {
  static const std::vector<dt::Codec> all = [] {
    const std::string idl =
        armstack::fuzz::read_file(armstack::fuzz::source_dir() / "idl/armstack.idl");
    std::vector<dt::Codec> out;
    const auto whole = dt::parse_idl(idl);
    for (const auto& name : whole.definition_order()) {
      if (!std::holds_alternative<dt::StructType>(whole.at(name))) continue;
      dt::ParseOptions o;
      o.top_level = name;
      out.emplace_back(dt::parse_idl(idl, o));
    }
    return out;
  }();
  return all;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& all = codecs();
  const dt::Codec& codec = all[data[0] % all.size()];
  const std::span<const uint8_t> sample(data + 1, size - 1);
  nlohmann::ordered_json first;
  try {
    first = codec.to_json(sample);
  } catch (const dt::Error&) {
    return 0;
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_cdr", std::string("to_json threw a non-dyntype error: ") + e.what());
  }
  try {
    (void)codec.to_row(sample);
    const auto enc = dt::plain_encapsulation((unsigned{sample[0]} << 8) | sample[1]);
    if (!enc) armstack::fuzz::bug("fuzz_cdr", "decoded a sample of an unknown representation");
    dt::EncodeOptions o;
    o.version = enc->xcdr2 ? dt::XcdrVersion::xcdr2 : dt::XcdrVersion::xcdr1;
    o.big_endian = !enc->little_endian;
    const auto bytes = codec.encode(first, o);
    const auto second = codec.to_json(bytes);
    if (second.dump() != first.dump()) {
      armstack::fuzz::bug("fuzz_cdr", "decode(encode(decode(x))) differs:\n" + first.dump() +
                                          "\n---\n" + second.dump());
    }
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_cdr", std::string("a decoded sample does not round-trip: ") +
                                        e.what() + "\n" + first.dump());
  }
  return 0;
}
