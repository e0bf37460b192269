#pragma once
/// \file A small CSV reader for experiment tables and force records: one header line, comma
/// separated, optional double quotes, lines starting with '#' are comments (the examples label
/// themselves synthetic there).
#include <cstddef>
#include <string>
#include <vector>

namespace rodpull::analysis {

/// A CSV file held as text cells; numbers are parsed on access so that messages can name the
/// file, line and column of a bad value.
struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> line_numbers;  ///< 1-based line of each row in the file

  /// Index of `name` in the header, or -1.
  [[nodiscard]] int column(const std::string& name) const;
  /// Index of `name`; throws InputError naming the file and the columns present if missing.
  [[nodiscard]] std::size_t require_column(const std::string& name) const;
  /// Cell (row, col) as a double; throws InputError naming file, line, column and text.
  [[nodiscard]] double number(std::size_t row, std::size_t col) const;
};

/// Reads `path`; throws InputError if it cannot be opened, has no header, or a row has a
/// different number of cells than the header.
CsvTable read_csv(const std::string& path);

/// Splits one CSV line into cells (handles "quoted, cells" and doubled quotes).
std::vector<std::string> split_csv_line(const std::string& line);

/// Quotes a cell for CSV output when it contains a comma, a quote or spaces at its ends.
std::string csv_escape(const std::string& cell);

}  // namespace rodpull::analysis
