// The one rule for numbers in OBJ and MTL records.
#pragma once

#include <string>
#include <string_view>

#include "scene/input_warnings.h"

namespace radiosity {

struct ParsedNumber {
  enum class Status {
    ok,
    sign_before_exponent,  // "3.1+e2": read as 3.1e+2, the evident intent
    not_a_number,          // not decimal notation, or NaN, Inf, or beyond the range of double
  };
  Status status = Status::not_a_number;
  double value = 0.0;
};

// Decimal notation, as C's strtod in the "C" locale but without hexadecimal, NaN or infinity:
// an optional sign, digits with an optional point, an optional exponent ("e" or "E", an
// optional sign, digits); also "3.1+e2" and "3.1-e2", a sign before the "e", which some
// exporters write. Values too small for a double are 0; too large, not a number.
ParsedNumber parse_number(std::string_view word);

// A number of a record at `where` ("file:line"), part of `what` ("vertex", "Kd"): throws
// InputError when it is not one, counts a sign before the exponent in `warnings`.
double record_number(std::string_view word, const std::string& what, const std::string& where,
                     InputWarnings& warnings);

}  // namespace radiosity
