#pragma once

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace rl::io {

// Writes a drive-log CSV file: a header row, then one row per AddXxx...EndRow sequence, through
// a buffer flushed in large blocks. Doubles are written as the shortest text that reads back to
// the same value (std::to_chars), so a file written, read and written again is byte-identical.
// Values that the format cannot hold (NaN, infinity, text with ',' or a line break) are errors
// that name the file, the row and the column.
class CsvWriter {
 public:
  // Creates (truncates) `path` and writes the header.
  static StatusOr<CsvWriter> Open(const std::string& path, std::vector<std::string> header);

  CsvWriter(CsvWriter&&) = default;
  CsvWriter& operator=(CsvWriter&&) = default;
  ~CsvWriter();

  void AddDouble(double value);
  void AddInt(int64_t value);
  void AddText(std::string_view text);
  void AddEmpty();
  // Finishes the row; fails (and writes nothing of it) when a value was not representable or
  // the field count differs from the header's.
  Status EndRow();
  // Drops the fields added since the last EndRow().
  void AbortRow();

  // Flushes and closes; the file is complete only after an Ok Close().
  Status Close();

  const std::string& path() const { return path_; }
  int64_t rows_written() const { return rows_written_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  CsvWriter() = default;
  void BeginField();
  Status Flush();

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::vector<std::string> header_;
  std::string buffer_;
  size_t row_start_ = 0;      // Offset of the current row in buffer_.
  int field_count_ = 0;
  std::string row_error_;     // First problem of the current row, "" if none.
  int64_t rows_written_ = 0;
};

}  // namespace rl::io
