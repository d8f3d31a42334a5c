// The IDL parser (libs/dyntype) on any text: ParseError (or another
// dyntype::Error) or a type library that to_idl() writes and parse_idl()
// reads back to the same text, so a schema read from a recording or a
// peer's type information survives a round trip.
#include <cstddef>
#include <cstdint>
#include <string>

#include "armstack/dyntype/error.hpp"
#include "armstack/dyntype/idl.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace dt = armstack::dyntype;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  dt::TypeLibrary library;
  try {
    library = dt::parse_idl(text);
  } catch (const dt::Error&) {
    return 0;
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_idl",
                        std::string("parse_idl threw a non-dyntype error: ") + e.what());
  }
  std::string first;
  try {
    first = dt::to_idl(library);
  } catch (const dt::Error&) {
    return 0;  // documented: recursive types, sequences of anonymous arrays
  } catch (const std::exception& e) {
    armstack::fuzz::bug("fuzz_idl", std::string("to_idl threw a non-dyntype error: ") + e.what());
  }
  try {
    dt::ParseOptions again;
    again.top_level = library.top_level;
    const std::string second = dt::to_idl(dt::parse_idl(first, again));
    if (second != first) {
      armstack::fuzz::bug("fuzz_idl",
                          "to_idl(parse_idl(to_idl(x))) differs:\n" + first + "\n---\n" + second);
    }
  } catch (const std::exception& e) {
    armstack::fuzz::bug(
        "fuzz_idl", std::string("to_idl's own text does not parse: ") + e.what() + "\n" + first);
  }
  return 0;
}
