#include "tiro/io/text_table.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <string_view>

#include "tiro/io/error.hpp"

namespace tiro::io {
namespace {

std::vector<std::string_view> split(std::string_view s, char delim) {
  std::vector<std::string_view> out;
  if (delim == ' ') {
    std::size_t i = 0;
    while (i < s.size()) {
      while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
      if (i >= s.size()) break;
      std::size_t j = i;
      while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
      out.push_back(s.substr(i, j - i));
      i = j;
    }
  } else {
    std::size_t start = 0;
    for (std::size_t i = 0; i <= s.size(); ++i) {
      if (i == s.size() || s[i] == delim) {
        std::string_view f = s.substr(start, i - start);
        while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
        while (!f.empty() && (f.back() == ' ' || f.back() == '\t')) f.remove_suffix(1);
        out.push_back(f);
        start = i + 1;
      }
    }
  }
  return out;
}

}  // namespace

std::vector<NumericRow> read_numeric_table(const std::string& path, const TableFormat& fmt) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  std::vector<NumericRow> rows;
  std::string line;
  int line_no = 0;
  bool header_pending = fmt.header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string_view sv(line);
    while (!sv.empty() && (sv.front() == ' ' || sv.front() == '\t')) sv.remove_prefix(1);
    if (sv.empty()) continue;
    if (fmt.allow_comments && sv.front() == '#') continue;
    if (header_pending) {
      header_pending = false;
      continue;
    }
    const auto fields = split(sv, fmt.delimiter);
    if (static_cast<int>(fields.size()) != fmt.columns)
      throw InputError(path,
                       "expected " + std::to_string(fmt.columns) + " columns, found " +
                           std::to_string(fields.size()),
                       line_no);
    NumericRow row{line_no, std::vector<double>(fields.size())};
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const auto f = fields[c];
      double v = 0.0;
      const char* first = f.data();
      if (!f.empty() && f.front() == '+') ++first;
      const auto [ptr, ec] = std::from_chars(first, f.data() + f.size(), v);
      if (f.empty() || ec != std::errc() || ptr != f.data() + f.size())
        throw InputError(
            path, "column " + std::to_string(c + 1) + ": '" + std::string(f) + "' is not a number",
            line_no);
      if (!std::isfinite(v))
        throw InputError(path, "column " + std::to_string(c + 1) + ": value is NaN or infinite",
                         line_no);
      row.values[c] = v;
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

void require_increasing_time(const std::string& path, const std::vector<NumericRow>& rows) {
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].values[0] == rows[i - 1].values[0])
      throw InputError(
          path, "duplicate timestamp (same as line " + std::to_string(rows[i - 1].line) + ")",
          rows[i].line);
    if (rows[i].values[0] < rows[i - 1].values[0])
      throw InputError(path,
                       "timestamp goes backwards (unsorted; previous line " +
                           std::to_string(rows[i - 1].line) + ")",
                       rows[i].line);
  }
}

}  // namespace tiro::io
