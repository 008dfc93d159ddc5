// The strict CSV reader of config/data (prices, loads, ElaadNL tables) on arbitrary text:
// ConfigError or a table whose every row has the header's width.
#include <string>

#include "config/config_error.hpp"
#include "fuzz_util.hpp"
#include "charging/data/csv_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace pevsched;
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (const bool comments : {false, true}) {
    try {
      const CsvFile csv = CsvFile::Parse(text, "fuzz.csv", comments);
      for (const CsvFile::Row& row : csv.rows()) {
        fuzz::Check(row.fields.size() == csv.header().size(), "rows as wide as the header");
        for (size_t c = 0; c < row.fields.size(); ++c) {
          try {
            (void)csv.Number(row, c);
            (void)csv.Integer(row, c);
          } catch (const ConfigError&) {
          }
        }
      }
    } catch (const ConfigError&) {
    }
  }
  return 0;
}
