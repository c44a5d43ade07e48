// The one rule for numbers in OBJ and MTL records.
#include "scene/text_number.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

#include "util/input_error.h"

namespace radiosity {

namespace {

const WarningKind kSignBeforeExponent = {
    "sign before exponent", "a number with its exponent's sign before the 'e' ('3.1+e2')",
    "number with its exponent's sign before the 'e' read as 3.1e+2 would be",
    "numbers with their exponent's sign before the 'e' read as 3.1e+2 would be"};

bool is_digit(char c) { return c >= '0' && c <= '9'; }

size_t skip_digits(std::string_view word, size_t at) {
  while (at < word.size() && is_digit(word[at])) ++at;
  return at;
}

}  // namespace

ParsedNumber parse_number(std::string_view word) {
  ParsedNumber parsed;
  // The grammar first, so that from_chars sees only plain decimal notation.
  std::string plain;
  size_t at = 0;
  if (at < word.size() && (word[at] == '+' || word[at] == '-')) {
    if (word[at] == '-') plain += '-';
    ++at;
  }
  const size_t integer_end = skip_digits(word, at);
  size_t mantissa_end = integer_end;
  size_t digits = integer_end - at;
  if (mantissa_end < word.size() && word[mantissa_end] == '.') {
    const size_t fraction_end = skip_digits(word, mantissa_end + 1);
    digits += fraction_end - mantissa_end - 1;
    mantissa_end = fraction_end;
  }
  if (digits == 0) return parsed;
  plain.append(word.substr(at, mantissa_end - at));
  at = mantissa_end;
  bool sign_first = false;
  if (at < word.size()) {
    char sign = '+';
    if ((word[at] == '+' || word[at] == '-') && at + 1 < word.size() &&
        (word[at + 1] == 'e' || word[at + 1] == 'E')) {
      sign = word[at];
      sign_first = true;
      at += 2;
    } else if (word[at] == 'e' || word[at] == 'E') {
      ++at;
      if (at < word.size() && (word[at] == '+' || word[at] == '-')) sign = word[at++];
    } else {
      return parsed;
    }
    const size_t exponent_end = skip_digits(word, at);
    if (exponent_end == at || exponent_end != word.size()) return parsed;
    plain += 'e';
    plain += sign;
    plain.append(word.substr(at));
  }

  double value = 0.0;
  const auto [end, error] = std::from_chars(plain.data(), plain.data() + plain.size(), value);
  if (end != plain.data() + plain.size()) return parsed;
  if (error == std::errc::result_out_of_range) {
    // from_chars does not say whether it overflowed or underflowed; strtod does.
    value = std::strtod(plain.c_str(), nullptr);
    if (!std::isfinite(value)) return parsed;
  } else if (error != std::errc()) {
    return parsed;
  }
  parsed.value = value;
  parsed.status =
      sign_first ? ParsedNumber::Status::sign_before_exponent : ParsedNumber::Status::ok;
  return parsed;
}

double record_number(std::string_view word, const std::string& what, const std::string& where,
                     InputWarnings& warnings) {
  const ParsedNumber parsed = parse_number(word);
  if (parsed.status == ParsedNumber::Status::not_a_number) {
    throw InputError(where, what + ": '" + std::string(word) + "' is not a finite number");
  }
  if (parsed.status == ParsedNumber::Status::sign_before_exponent) {
    warnings.add(kSignBeforeExponent, where);
  }
  return parsed.value;
}

}  // namespace radiosity
