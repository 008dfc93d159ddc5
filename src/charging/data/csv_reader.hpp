#pragma once
// A strict CSV reader for the data files: a header row, optional double quotes, CRLF or LF,
// and (if allowed) '#' comment lines. Every error is a ConfigError naming the file, the line,
// the column and what was expected.
#include <cstdint>
#include <string>
#include <vector>

namespace pevsched {

class CsvFile {
 public:
  struct Row {
    int line = 0;  // 1-based line in the file
    std::vector<std::string> fields;
  };

  // Throws ConfigError if the file cannot be opened, is empty, or a row's field count differs
  // from the header's.
  static CsvFile Read(const std::string& path, bool allow_comments = false);
  // The same from text; `name` stands for the file in errors.
  static CsvFile Parse(const std::string& text, const std::string& name, bool allow_comments);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  int header_line() const { return header_line_; }
  const std::vector<Row>& rows() const { return rows_; }
  const std::vector<std::string>& comments() const { return comments_; }

  // Requires the header to be exactly `names` (in order).
  void RequireHeader(const std::vector<std::string>& names) const;
  // A finite number in column `col` of `row`; throws naming the column.
  double Number(const Row& row, size_t col) const;
  int64_t Integer(const Row& row, size_t col) const;

  [[noreturn]] void Fail(int line, const std::string& column, const std::string& expected) const;

 private:
  std::string path_;
  std::vector<std::string> header_;
  int header_line_ = 0;
  std::vector<Row> rows_;
  std::vector<std::string> comments_;  // text after '#', in order
};

}  // namespace pevsched
