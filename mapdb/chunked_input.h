#pragma once

// A document read in chunks: the one input of the streamed GeoJSON and XML readers.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <string_view>

#include "common/status.h"

namespace rl::mapdb {

// The document: a file read in chunks, or a text already in memory (read in chunks as well,
// never copied as a whole).
struct DocumentInput {
  static DocumentInput File(std::string path) { return DocumentInput{std::move(path), {}, true}; }
  static DocumentInput Text(std::string_view text) { return DocumentInput{{}, text, false}; }
  std::string path;
  std::string_view text;
  bool is_file = false;
};

// Reads a DocumentInput front to back, a chunk at a time.
class ChunkedSource {
 public:
  explicit ChunkedSource(DocumentInput input) : input_(std::move(input)) {}

  // Opens the file (NotFound naming it) and learns its size; a text is always open.
  Status Open();
  // Appends up to `chunk` (at least 1) bytes to *buf and returns how many; 0 at the end of the
  // input or after a read error (then status() is DataLoss naming the file).
  size_t Append(size_t chunk, std::string* buf);

  const Status& status() const { return status_; }
  int64_t bytes_read() const { return bytes_read_; }    // Appended so far.
  int64_t bytes_total() const { return bytes_total_; }  // Input size (0 until opened).

 private:
  DocumentInput input_;
  std::ifstream file_;
  Status status_;
  int64_t bytes_read_ = 0;
  int64_t bytes_total_ = 0;
};

}  // namespace rl::mapdb
