#include "localizer/io/csv_writer.h"

#include <cerrno>
#include <cmath>
#include <cstring>

#include "localizer/io/csv_reader.h"

namespace rl::io {
namespace {
constexpr size_t kFlushBytes = 1 << 20;
}  // namespace

StatusOr<CsvWriter> CsvWriter::Open(const std::string& path, std::vector<std::string> header) {
  RL_CHECK(!header.empty());
  CsvWriter w;
  w.path_ = path;
  errno = 0;
  w.file_.reset(std::fopen(path.c_str(), "wb"));
  if (!w.file_) {
    return PermissionDeniedError(path + ": cannot create: " +
                                 (errno != 0 ? std::strerror(errno) : "unknown error"));
  }
  for (size_t i = 0; i < header.size(); ++i) {
    if (i > 0) w.buffer_.push_back(',');
    w.buffer_.append(header[i]);
  }
  w.buffer_.push_back('\n');
  w.header_ = std::move(header);
  w.row_start_ = w.buffer_.size();
  return w;
}

CsvWriter::~CsvWriter() {
  // An unclosed writer still writes what it has; errors are only reported by Close().
  if (file_) {
    buffer_.resize(row_start_);
    std::fwrite(buffer_.data(), 1, buffer_.size(), file_.get());
  }
}

void CsvWriter::BeginField() {
  if (field_count_ > 0) buffer_.push_back(',');
  ++field_count_;
}

void CsvWriter::AddDouble(double value) {
  const int column = field_count_;
  BeginField();
  if (!std::isfinite(value)) {
    if (row_error_.empty() && column < static_cast<int>(header_.size())) {
      row_error_ = "column '" + header_[column] + "': " + (std::isnan(value) ? "NaN" : "infinity") +
                   " cannot be written";
    }
    return;
  }
  AppendShortestDouble(value, &buffer_);
}

void CsvWriter::AddInt(int64_t value) {
  BeginField();
  buffer_.append(std::to_string(value));
}

void CsvWriter::AddText(std::string_view text) {
  const int column = field_count_;
  BeginField();
  if (text.find_first_of(",\n\r") != std::string_view::npos) {
    if (row_error_.empty() && column < static_cast<int>(header_.size())) {
      row_error_ = "column '" + header_[column] + "': text '" + std::string(text) +
                   "' holds a comma or line break, which the format cannot quote";
    }
    return;
  }
  buffer_.append(text);
}

void CsvWriter::AddEmpty() { BeginField(); }

Status CsvWriter::EndRow() {
  RL_CHECK(file_ != nullptr);
  const int64_t row = rows_written_ + 1;
  if (row_error_.empty() && field_count_ != static_cast<int>(header_.size())) {
    row_error_ = std::to_string(field_count_) + " fields where the header has " +
                 std::to_string(header_.size());
  }
  field_count_ = 0;
  if (!row_error_.empty()) {
    const Status error = InvalidArgumentError(path_ + ": row " + std::to_string(row) +
                                              " (line " + std::to_string(row + 1) +
                                              "): " + row_error_);
    row_error_.clear();
    buffer_.resize(row_start_);
    return error;
  }
  buffer_.push_back('\n');
  ++rows_written_;
  row_start_ = buffer_.size();
  if (buffer_.size() >= kFlushBytes) return Flush();
  return Status::Ok();
}

void CsvWriter::AbortRow() {
  buffer_.resize(row_start_);
  field_count_ = 0;
  row_error_.clear();
}

Status CsvWriter::Flush() {
  buffer_.resize(row_start_);
  if (!buffer_.empty() &&
      std::fwrite(buffer_.data(), 1, buffer_.size(), file_.get()) != buffer_.size()) {
    return DataLossError(path_ + ": write failed: " + std::strerror(errno));
  }
  buffer_.clear();
  row_start_ = 0;
  return Status::Ok();
}

Status CsvWriter::Close() {
  if (!file_) return Status::Ok();
  Status status = Flush();
  std::FILE* f = file_.release();
  if (std::fclose(f) != 0 && status.ok()) {
    status = DataLossError(path_ + ": close failed: " + std::strerror(errno));
  }
  return status;
}

}  // namespace rl::io
