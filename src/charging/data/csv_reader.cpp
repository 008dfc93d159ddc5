#include "charging/data/csv_reader.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "config/config_error.hpp"
#include "config/read_file.hpp"

namespace pevsched {
namespace {

// Splits one line; a field may be double-quoted ("" inside quotes is a quote). Returns false
// on an unterminated quote.
bool SplitLine(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::string field;
  bool quoted = false, was_quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') field += '"', ++k;
      else if (c == '"') quoted = false;
      else field += c;
    } else if (c == '"' && field.empty() && !was_quoted) {
      quoted = was_quoted = true;
    } else if (c == ',') {
      fields->push_back(field);
      field.clear();
      was_quoted = false;
    } else {
      field += c;
    }
  }
  fields->push_back(field);
  return !quoted;
}

std::string Trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

}  // namespace

CsvFile CsvFile::Read(const std::string& path, bool allow_comments) {
  return Parse(ReadInputFile(path), path, allow_comments);
}

CsvFile CsvFile::Parse(const std::string& text, const std::string& name, bool allow_comments) {
  CsvFile csv;
  csv.path_ = name;
  std::stringstream in(text);
  int line_no = 0;
  std::vector<std::string> fields;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 BOM
    if (Trim(line).empty()) continue;
    if (allow_comments && Trim(line)[0] == '#') {
      csv.comments_.push_back(Trim(Trim(line).substr(1)));
      continue;
    }
    if (!SplitLine(line, &fields)) csv.Fail(line_no, "", "a closing double quote");
    for (std::string& f : fields) f = Trim(f);
    if (csv.header_.empty()) {
      csv.header_ = fields;
      csv.header_line_ = line_no;
      continue;
    }
    if (fields.size() != csv.header_.size())
      csv.Fail(line_no, "", fmt::format("expected {} comma-separated fields (as in the header), got {}",
                                        csv.header_.size(), fields.size()));
    csv.rows_.push_back({line_no, fields});
  }
  if (csv.header_.empty()) csv.Fail(0, "", "expected a header row, the file is empty");
  return csv;
}

void CsvFile::RequireHeader(const std::vector<std::string>& names) const {
  if (header_ == names) return;
  std::string want;
  for (const auto& n : names) want += (want.empty() ? "" : ",") + n;
  Fail(header_line_, "", "expected the header '" + want + "'");
}

double CsvFile::Number(const Row& row, size_t col) const {
  const std::string& s = row.fields[col];
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    Fail(row.line, header_[col], "expected a finite number, got '" + s + "'");
  return v;
}

int64_t CsvFile::Integer(const Row& row, size_t col) const {
  const std::string& s = row.fields[col];
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    Fail(row.line, header_[col], "expected an integer, got '" + s + "'");
  return v;
}

void CsvFile::Fail(int line, const std::string& column, const std::string& expected) const {
  throw ConfigError(path_, line, column, expected);
}

}  // namespace pevsched
