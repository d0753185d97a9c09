// Line-oriented numeric tables (CSV, TUM, KITTI) with errors that name the file and the line.
#pragma once

#include <string>
#include <vector>

namespace tiro::io {

struct NumericRow {
  int line = 0;  ///< 1-based line number in the file
  std::vector<double> values;
};

struct TableFormat {
  char delimiter = ',';        ///< ',' for CSV; ' ' splits on any run of spaces/tabs
  int columns = 0;             ///< required number of columns on every data line
  bool header = false;         ///< first non-empty line is a header and is skipped
  bool allow_comments = true;  ///< lines starting with '#' are skipped
};

/// Reads every data line; throws InputError("<file> line N: ...") on a wrong column count, a
/// field that is not a number, or a NaN/inf value. Throws InputError if the file cannot be opened.
std::vector<NumericRow> read_numeric_table(const std::string& path, const TableFormat& format);

/// Checks that column 0 strictly increases; names the first offending line.
void require_increasing_time(const std::string& path, const std::vector<NumericRow>& rows);

}  // namespace tiro::io
