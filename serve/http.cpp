#include "serve/http.h"

#include <sstream>

// Last: httplib.h pulls in <resolv.h>, whose `_res` macro breaks Eigen's headers (which
// the project's headers may include).
#include <httplib.h>

namespace swarmgrid::serve {
namespace {

using nlohmann::json;

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decoded(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '+') {
      out += ' ';
    } else if (s[i] == '%' && i + 2 < s.size() && hex_digit(s[i + 1]) >= 0 &&
               hex_digit(s[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

std::string dump(const nlohmann::json& j) {
  // Worker error texts are stored as given; never let an odd byte turn a page into a 500.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

bool is_api_path(const std::string& path) {
  return path.rfind("/api/", 0) == 0 || path == "/api";
}

// The query of the request target, split at the FIRST '=' of each item: httplib's own parser
// keeps only the text after the last one, and `fix=groups=3` needs both.
Params query_of(const httplib::Request& req) {
  Params p;
  const auto q = req.target.find('?');
  if (q == std::string::npos) return p;
  std::stringstream items(req.target.substr(q + 1));
  std::string item;
  while (std::getline(items, item, '&')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    p.emplace(percent_decoded(item.substr(0, eq)),
              eq == std::string::npos ? "" : percent_decoded(item.substr(eq + 1)));
  }
  return p;
}

Params params_of(const httplib::Request& req) {
  Params p = query_of(req);
  p.erase("token");
  return p;
}

void send_json(httplib::Response& res, const std::string& body) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& sentence, bool api) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  if (api) {
    res.set_content(dump(json{{"error", sentence}, {"status", status}}) + "\n", "application/json");
  } else {
    res.set_content(sentence + "\n", "text/plain; charset=utf-8");
  }
}

}  // namespace swarmgrid::serve
