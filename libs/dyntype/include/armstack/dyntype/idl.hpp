#pragma once
// The type model as OMG IDL text and back. The text is what an MCAP schema
// with encoding "omgidl" holds: Foxglove's @foxglove/omgidl-parser reads it
// (modules, @final/@appendable/@mutable structs, @key members, enums,
// typedefs, constants, sequence<T, N>, T name[N][M], string<N>).
#include <string>
#include <string_view>

#include "armstack/dyntype/model.hpp"

namespace armstack::dyntype {

// Every constant and type of `library`, each type after the types it uses,
// in its modules; type references are written fully scoped ("armstack::SampleStamp"),
// so the top-level type is found by its scoped name. Enumerators get
// @value(N) only where the value is not the previous one + 1, enums
// @bit_bound(N) only when it is not 32. Throws Error for a recursive type and
// for a sequence of an anonymous array (IDL needs a typedef there).
//
// Foxglove's parser reads all of it except: sequence<sequence<T>> and
// sequence<T> name[N] (it has no nested or arrays of sequences), typedefs of
// typedefs, char constants; it also reads every enum as uint32 (bit bound 32).
std::string to_idl(const TypeLibrary& library);

struct ParseOptions {
  // The topic type; empty: the last struct of the text.
  std::string top_level;
  // For structs without @final/@appendable/@mutable/@extensibility. The IDL
  // standard says appendable; the project's idlc runs with
  // DEFAULT_EXTENSIBILITY final, which Cyclone's type information then shows.
  Extensibility default_extensibility = Extensibility::final_;
};

// Parses the subset to_idl() writes plus what hand-written IDL such as
// idl/armstack.idl uses: // and /* */ comments, preprocessor lines (ignored),
// modules (reopened too), structs (forward declarations; a base struct's
// members are folded in), enums (@value, @bit_bound), typedefs, constants
// with integer/float/string/boolean expressions (+ - * / % & | ^ ~ and
// parentheses), sequence<T[, N]>, string<N>, multi-dimensional arrays, several
// declarators per member, IDL 3 integer spellings (short, unsigned long long,
// ...). Annotations other than @final, @appendable, @mutable,
// @extensibility, @key, @value and @bit_bound are skipped. Throws ParseError
// with the line and column and what was expected; unions, maps, wide
// characters and strings, long double, fixed and @optional are rejected
// there too.
TypeLibrary parse_idl(std::string_view text, const ParseOptions& options = {});

}  // namespace armstack::dyntype
