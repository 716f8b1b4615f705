#pragma once

// JSON a person wrote (spec files, scenario files), read strictly: what nlohmann::json would
// accept silently or report as an internal error is refused with a sentence naming the key.

#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace swarmgrid {

// The text is not JSON at all; what() is the parser's own detail, "parse error at line 2,
// column 1: ...", for the caller's "FILE is not valid JSON (...)" sentence.
struct JsonSyntaxError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct JsonInputRules {
  // How a sentence names the key at a path such as "axes[0].values[1]": e.g. "spec key " + path.
  std::function<std::string(const std::string& path)> name_key;
  // Every number must be exactly the decimal it is written as (a spec's values are exact
  // decimals): one that a double cannot hold digit for digit is refused instead of rounded.
  bool exact_numbers = false;
};

// Parses `text`. Throws JsonSyntaxError when it is not JSON, and std::invalid_argument with one
// sentence when an object repeats a key, a number is beyond a double's range (1e400), or, with
// `exact_numbers`, a number has more digits than a double keeps.
nlohmann::json parse_json_input(const std::string& text, const JsonInputRules& rules);

}  // namespace swarmgrid
