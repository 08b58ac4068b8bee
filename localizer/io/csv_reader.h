#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace rl::io {

// The columns a stream reader asks for: required ones must be in the header, optional ones may
// be. A column is addressed by its slot: required columns first, then optional ones, in the
// order given here. Columns of the file that are in neither list are ignored.
struct CsvColumns {
  std::vector<std::string_view> required;
  std::vector<std::string_view> optional;
  int num_slots() const { return static_cast<int>(required.size() + optional.size()); }
};

// Reads a drive-log CSV file (drive-log spec: header row, comma separated, `.` decimal point,
// no quoting) one row at a time through a fixed-size buffer, so that memory does not grow with
// the file. Numbers are parsed with std::from_chars. Every error names the file, the line
// (the header is line 1) and, for a field, the column:
//   "<path>:1234: column 'doppler': 'abc' is not a number".
class CsvReader {
 public:
  // Opens `path` and reads its header. Fails when the file cannot be opened, is empty, lacks a
  // required column (named in the message) or names a column twice.
  static StatusOr<CsvReader> Open(const std::string& path, const CsvColumns& columns);

  CsvReader(CsvReader&&) = default;
  CsvReader& operator=(CsvReader&&) = default;

  // Advances to the next data row: true when there is one, false at the end of the file.
  // Fails on a row whose field count differs from the header's (e.g. a truncated last line),
  // on an empty line, and on read errors.
  StatusOr<bool> Next();

  // Whether the header has the column of `slot` (always true for required columns).
  bool HasColumn(int slot) const { return field_of_slot_[slot] >= 0; }
  // The text of the current row in the column of `slot`, trimmed; "" when the column is absent.
  std::string_view Field(int slot) const;

  // Field parsers. "Required" fails on an empty field; "optional" gives nullopt for an absent
  // column or an empty field. Numbers must be finite (no NaN/inf).
  Status RequiredDouble(int slot, double* out) const;
  Status OptionalDouble(int slot, std::optional<double>* out) const;
  Status RequiredInt(int slot, int64_t* out) const;
  Status OptionalInt(int slot, std::optional<int64_t>* out) const;
  Status RequiredText(int slot, std::string_view* out) const;

  // "<path>:<line>: column '<name>': <message>" for the current row.
  Status FieldError(int slot, std::string_view message) const;
  // "<path>:<line>: <message>" for the current row.
  Status LineError(std::string_view message) const;

  // The optional columns that the header has, in the order of CsvColumns::optional.
  std::vector<std::string> PresentOptionalColumns() const;
  std::string_view ColumnName(int slot) const;

  const std::string& path() const { return path_; }
  int64_t line_number() const { return line_number_; }
  // Bytes of the file consumed so far (for progress and throughput figures).
  int64_t bytes_consumed() const { return bytes_consumed_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };

  CsvReader() = default;
  // Reads the next raw line into line_ (without the newline or a trailing '\r'). False at EOF.
  StatusOr<bool> ReadLine();
  Status FillBuffer();
  void SplitLine();

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  CsvColumns columns_;
  std::vector<std::string> header_;
  std::vector<int> field_of_slot_;       // Field index of each slot in the row, -1 if absent.

  std::vector<char> buffer_;
  size_t begin_ = 0;                     // Unconsumed bytes are buffer_[begin_, end_).
  size_t end_ = 0;
  bool eof_ = false;
  bool line_unterminated_ = false;       // The current line is the last one and has no '\n'.

  std::string_view line_;
  std::vector<std::string_view> fields_;
  int64_t line_number_ = 0;
  int64_t bytes_consumed_ = 0;
};

// Parses the whole of `text` as a finite double (an optional leading '+' is accepted).
// Returns false for anything else, including NaN and infinity.
bool ParseFiniteDouble(std::string_view text, double* out);
// Parses the whole of `text` as a base-10 integer.
bool ParseInt64(std::string_view text, int64_t* out);
// Shortest text that reads back to the same double (std::to_chars).
void AppendShortestDouble(double value, std::string* out);
std::string ShortestDouble(double value);

}  // namespace rl::io
