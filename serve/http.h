#pragma once

// The HTTP side the dashboard's parts share: a request's parameters, and JSON and error
// responses. httplib's types are only named here, so includers need not include httplib.h
// (which must come last wherever it is included).

#include <nlohmann/json.hpp>
#include <string>

#include "serve/api.h"

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace swarmgrid::serve {

// JSON text of `j`, with any invalid UTF-8 replaced.
std::string dump(const nlohmann::json& j);

// True for /api and everything under /api/: those answer in JSON, pages in plain text.
bool is_api_path(const std::string& path);

// The query of the request target, every item split at its first '='.
Params query_of(const httplib::Request& req);
// The request's parameters without the token (which only authenticates).
Params params_of(const httplib::Request& req);

// A JSON body, never cached by the browser.
void send_json(httplib::Response& res, const std::string& body);
// `status` with one sentence: {"error", "status"} for the API, plain text for pages.
void send_error(httplib::Response& res, int status, const std::string& sentence, bool api);

}  // namespace swarmgrid::serve
