#include "search/json_input.h"

#include <cstdlib>
#include <set>
#include <utility>
#include <vector>

#include "common/text.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

// nlohmann's own DOM builder does the building; this only watches the events go by, knowing at
// each moment which key is being read.
class StrictReader {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  StrictReader(json& out, const JsonInputRules& rules) : dom_(out, false), rules_(rules) {}

  std::string problem;  // the sentence when a rule is broken
  std::string syntax;   // the parser's detail when the text is not JSON

  bool null() { return element() && dom_.null(); }
  bool boolean(bool v) { return element() && dom_.boolean(v); }
  bool number_integer(number_integer_t v) { return element() && dom_.number_integer(v); }
  bool number_unsigned(number_unsigned_t v) { return element() && dom_.number_unsigned(v); }
  bool number_float(number_float_t v, const string_t& text) {
    if (!element()) return false;
    if (rules_.exact_numbers && !exact(v, text)) {
      problem = rules_.name_key(path()) + " is " + text +
                ", which a number cannot hold digit for digit (it would be read as " +
                shortest_text(v) + "); give at most 15 significant digits.";
      return false;
    }
    return dom_.number_float(v, text);
  }
  bool string(string_t& v) { return element() && dom_.string(v); }
  bool binary(binary_t& v) { return element() && dom_.binary(v); }
  bool start_object(std::size_t n) {
    if (!element()) return false;
    levels_.push_back(Level{true, {}, -1, {}});
    return dom_.start_object(n);
  }
  bool key(string_t& k) {
    Level& level = levels_.back();
    level.name = k;
    if (!level.keys.insert(k).second) {
      problem = rules_.name_key(path()) + " is given twice; give each key once.";
      return false;
    }
    return dom_.key(k);
  }
  bool end_object() {
    levels_.pop_back();
    return dom_.end_object();
  }
  bool start_array(std::size_t n) {
    if (!element()) return false;
    levels_.push_back(Level{false, {}, -1, {}});
    return dom_.start_array(n);
  }
  bool end_array() {
    levels_.pop_back();
    return dom_.end_array();
  }
  bool parse_error(std::size_t, const std::string& token, const nlohmann::detail::exception& e) {
    if (e.id == 406) {  // out_of_range: a number that overflows a double
      problem = rules_.name_key(path()) + " is " + token +
                ", which is beyond the range of a number (about ±1.8e308).";
      return false;
    }
    // what() is "[json.exception.parse_error.101] parse error at line 1, column 2: ...".
    syntax = e.what();
    if (auto pos = syntax.find("] "); pos != std::string::npos) syntax.erase(0, pos + 2);
    return false;
  }

 private:
  struct Level {
    bool object;
    std::string name;  // the key being read (objects)
    long index = -1;   // the element being read (arrays)
    std::set<std::string> keys;
  };

  // Every value in an array is its next element.
  bool element() {
    if (!levels_.empty() && !levels_.back().object) ++levels_.back().index;
    return true;
  }

  std::string path() const {
    std::string out;
    for (const Level& l : levels_) {
      if (l.object) {
        out += (out.empty() ? "" : ".") + l.name;
      } else {
        // Appended piece by piece: GCC 12 at -O3 warns falsely (-Wrestrict) on "[" + string&&.
        out += '[';
        out += std::to_string(l.index < 0 ? 0 : l.index);
        out += ']';
      }
    }
    return out.empty() ? "(the top level)" : out;
  }

  // A JSON number as its significant digits and the power of ten of the last one:
  // "-0.0120e3" and "-12" are both {"-12", 0}.
  static std::pair<std::string, long> significand(const std::string& text) {
    std::string digits;
    long exponent = 0;
    size_t i = 0;
    const bool negative = !text.empty() && text[0] == '-';
    if (negative) ++i;
    bool after_point = false;
    for (; i < text.size() && text[i] != 'e' && text[i] != 'E'; ++i) {
      if (text[i] == '.') {
        after_point = true;
        continue;
      }
      digits += text[i];
      if (after_point) --exponent;
    }
    if (i < text.size()) exponent += std::strtol(text.c_str() + i + 1, nullptr, 10);
    const size_t first = digits.find_first_not_of('0');
    if (first == std::string::npos) return {"0", 0};
    digits.erase(0, first);
    while (digits.back() == '0') {
      digits.pop_back();
      ++exponent;
    }
    return {(negative ? "-" : "") + digits, exponent};
  }

  // The decimal written is the decimal the double reads back as (its shortest form).
  static bool exact(double v, const std::string& text) {
    return significand(text) == significand(shortest_text(v));
  }

  nlohmann::detail::json_sax_dom_parser<json> dom_;
  const JsonInputRules& rules_;
  std::vector<Level> levels_;
};

}  // namespace

json parse_json_input(const std::string& text, const JsonInputRules& rules) {
  json out;
  StrictReader reader(out, rules);
  if (!json::sax_parse(text, &reader)) {
    if (!reader.problem.empty()) throw std::invalid_argument(reader.problem);
    throw JsonSyntaxError(reader.syntax.empty() ? "unreadable" : reader.syntax);
  }
  return out;
}

}  // namespace swarmgrid
