// What nlohmann's parser does not bound or locate: nesting depth and numbers beyond double.
#pragma once

#include <string>

namespace radiosity {

// Throws InputError at file:line where the JSON text nests deeper than `max_depth` or holds a
// number too large for a double (1e309); passes anything else on to the parser, syntax errors
// included.
void check_json_limits(const std::string& path, const std::string& text, int max_depth);

}  // namespace radiosity
