// Tables as text: aligned columns for people, CSV and JSON for programs.

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "common/text.h"
#include "render/render.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

std::string scalar_text(const json& v, bool human) {
  if (v.is_null()) return human ? "-" : "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) {
    if (!human) return shortest_text(v.get<double>());
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  if (v.is_number()) return v.dump();
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

Format parse_format(const std::string& text) {
  if (text == "table") return Format::table;
  if (text == "csv") return Format::csv;
  if (text == "json") return Format::json;
  throw std::invalid_argument("--format must be table, csv or json, not \"" + text + "\".");
}

std::string format_table(const Table& table, Format format) {
  std::ostringstream out;
  switch (format) {
    case Format::json: {
      json rows = json::array();
      for (const auto& row : table.rows) {
        json object = json::object();
        for (size_t i = 0; i < table.columns.size(); ++i) object[table.columns[i]] = row[i];
        rows.push_back(std::move(object));
      }
      // ordered keys read better: dump each row with columns in table order.
      out << "[";
      for (size_t r = 0; r < table.rows.size(); ++r) {
        out << (r ? ",\n " : "\n ") << "{";
        for (size_t i = 0; i < table.columns.size(); ++i) {
          out << (i ? ", " : "") << json(table.columns[i]).dump() << ": "
              << table.rows[r][i].dump();
        }
        out << "}";
      }
      out << (table.rows.empty() ? "]\n" : "\n]\n");
      break;
    }
    case Format::csv: {
      for (size_t i = 0; i < table.columns.size(); ++i) {
        out << (i ? "," : "") << csv_field(table.columns[i]);
      }
      out << '\n';
      for (const auto& row : table.rows) {
        for (size_t i = 0; i < row.size(); ++i) {
          out << (i ? "," : "") << csv_field(scalar_text(row[i], false));
        }
        out << '\n';
      }
      break;
    }
    case Format::table: {
      std::vector<std::vector<std::string>> cells;
      std::vector<size_t> width(table.columns.size());
      for (size_t i = 0; i < table.columns.size(); ++i) width[i] = table.columns[i].size();
      for (const auto& row : table.rows) {
        cells.emplace_back();
        for (size_t i = 0; i < row.size(); ++i) {
          cells.back().push_back(scalar_text(row[i], true));
          width[i] = std::max(width[i], cells.back().back().size());
        }
      }
      auto line = [&](const std::vector<std::string>& fields) {
        for (size_t i = 0; i < fields.size(); ++i) {
          if (i) out << "  ";
          out << std::string(width[i] - fields[i].size(), ' ') << fields[i];
        }
        out << '\n';
      };
      line(table.columns);
      for (const auto& row : cells) line(row);
      break;
    }
  }
  return out.str();
}

}  // namespace swarmgrid
