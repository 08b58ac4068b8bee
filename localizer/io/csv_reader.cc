#include "localizer/io/csv_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

namespace rl::io {
namespace {

constexpr size_t kBufferBytes = 1 << 18;       // 256 KiB read size.
constexpr size_t kMaxLineBytes = 1 << 24;      // A longer line is not a drive-log row.

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The offending text, quoted and shortened for messages.
std::string Quote(std::string_view s) {
  constexpr size_t kMax = 40;
  std::string q = "'";
  q.append(s.substr(0, kMax));
  if (s.size() > kMax) q.append("...");
  q.append("'");
  return q;
}

// An optional leading '+' (from_chars takes only '-'); "+-1" is not a number.
std::string_view StripPlus(std::string_view text) {
  if (text.size() >= 2 && text.front() == '+' && text[1] != '-' && text[1] != '+') {
    text.remove_prefix(1);
  }
  return text;
}

}  // namespace

bool ParseFiniteDouble(std::string_view text, double* out) {
  text = StripPlus(text);
  if (text.empty()) return false;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return false;
  if (!std::isfinite(value)) return false;
  *out = value;
  return true;
}

bool ParseInt64(std::string_view text, int64_t* out) {
  text = StripPlus(text);
  if (text.empty()) return false;
  int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return false;
  *out = value;
  return true;
}

void AppendShortestDouble(double value, std::string* out) {
  // Shortest round-trip digits; plain decimal notation (0.0004, not 4e-04) for ordinary
  // magnitudes, so that files stay readable by eye and by tools that dislike exponents.
  char buf[400];
  const double magnitude = std::abs(value);
  const bool plain = magnitude == 0.0 || (magnitude >= 1e-5 && magnitude < 1e16);
  const auto [ptr, ec] =
      plain ? std::to_chars(buf, buf + sizeof(buf), value, std::chars_format::fixed)
            : std::to_chars(buf, buf + sizeof(buf), value);
  RL_CHECK(ec == std::errc());
  out->append(buf, ptr);
}

std::string ShortestDouble(double value) {
  std::string s;
  AppendShortestDouble(value, &s);
  return s;
}

StatusOr<CsvReader> CsvReader::Open(const std::string& path, const CsvColumns& columns) {
  CsvReader r;
  r.path_ = path;
  r.columns_ = columns;
  errno = 0;
  r.file_.reset(std::fopen(path.c_str(), "rb"));
  if (!r.file_) {
    const std::string why = errno != 0 ? std::strerror(errno) : "cannot open";
    return NotFoundError(path + ": " + why);
  }
  r.buffer_.resize(kBufferBytes);

  RL_ASSIGN_OR_RETURN(const bool has_header, r.ReadLine());
  if (!has_header) return InvalidArgumentError(path + ":1: empty file, expected a header row");
  std::string_view header_line = r.line_;
  if (header_line.substr(0, 3) == "\xEF\xBB\xBF") header_line.remove_prefix(3);  // UTF-8 BOM.
  r.line_ = header_line;
  r.SplitLine();
  for (const std::string_view f : r.fields_) r.header_.emplace_back(Trim(f));

  for (size_t i = 0; i < r.header_.size(); ++i) {
    if (r.header_[i].empty()) {
      return r.LineError("header field " + std::to_string(i + 1) + " is empty");
    }
    for (size_t j = 0; j < i; ++j) {
      if (r.header_[j] == r.header_[i]) {
        return r.LineError("column '" + r.header_[i] + "' appears twice in the header");
      }
    }
  }
  r.field_of_slot_.assign(columns.num_slots(), -1);
  for (int slot = 0; slot < columns.num_slots(); ++slot) {
    const std::string_view name = r.ColumnName(slot);
    for (size_t i = 0; i < r.header_.size(); ++i) {
      if (r.header_[i] == name) r.field_of_slot_[slot] = static_cast<int>(i);
    }
    if (slot < static_cast<int>(columns.required.size()) && r.field_of_slot_[slot] < 0) {
      return r.LineError("missing required column '" + std::string(name) + "'");
    }
  }
  return r;
}

std::string_view CsvReader::ColumnName(int slot) const {
  const int num_required = static_cast<int>(columns_.required.size());
  return slot < num_required ? columns_.required[slot] : columns_.optional[slot - num_required];
}

Status CsvReader::FillBuffer() {
  // Keep the unconsumed tail, then read behind it; grow only for a line longer than the buffer.
  if (begin_ > 0) {
    std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  if (end_ == buffer_.size()) {
    if (buffer_.size() >= kMaxLineBytes) {
      return InvalidArgumentError(path_ + ":" + std::to_string(line_number_ + 1) +
                                  ": line longer than " + std::to_string(kMaxLineBytes) +
                                  " bytes");
    }
    buffer_.resize(buffer_.size() * 2);
  }
  const size_t n = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_.get());
  end_ += n;
  if (n == 0) {
    if (std::ferror(file_.get())) {
      return DataLossError(path_ + ":" + std::to_string(line_number_ + 1) + ": read error: " +
                           std::strerror(errno));
    }
    eof_ = true;
  }
  return Status::Ok();
}

StatusOr<bool> CsvReader::ReadLine() {
  size_t scanned = begin_;  // Bytes before `scanned` are known to hold no '\n'.
  while (true) {
    const void* nl = std::memchr(buffer_.data() + scanned, '\n', end_ - scanned);
    if (nl != nullptr) {
      const size_t pos = static_cast<const char*>(nl) - buffer_.data();
      line_ = std::string_view(buffer_.data() + begin_, pos - begin_);
      bytes_consumed_ += static_cast<int64_t>(pos + 1 - begin_);
      begin_ = pos + 1;
      break;
    }
    if (eof_) {
      if (begin_ == end_) return false;
      line_ = std::string_view(buffer_.data() + begin_, end_ - begin_);
      bytes_consumed_ += static_cast<int64_t>(end_ - begin_);
      begin_ = end_;
      line_unterminated_ = true;
      break;
    }
    const size_t scanned_bytes = end_ - begin_;
    RL_RETURN_IF_ERROR(FillBuffer());
    scanned = begin_ + scanned_bytes;
  }
  if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
  ++line_number_;
  return true;
}

void CsvReader::SplitLine() {
  fields_.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line_.find(',', start);
    if (comma == std::string_view::npos) {
      fields_.push_back(line_.substr(start));
      return;
    }
    fields_.push_back(line_.substr(start, comma - start));
    start = comma + 1;
  }
}

StatusOr<bool> CsvReader::Next() {
  RL_ASSIGN_OR_RETURN(const bool has_line, ReadLine());
  if (!has_line) return false;
  if (Trim(line_).empty()) return LineError("empty line (every line after the header is a row)");
  SplitLine();
  if (fields_.size() != header_.size()) {
    std::string msg = std::to_string(fields_.size()) + " fields where the header has " +
                      std::to_string(header_.size());
    if (fields_.size() < header_.size()) {
      msg += " (the row ends at column '" + header_[fields_.size() - 1] + "')";
    }
    if (line_unterminated_) msg += "; the last line has no newline: truncated file?";
    return LineError(msg);
  }
  return true;
}

std::string_view CsvReader::Field(int slot) const {
  const int field = field_of_slot_[slot];
  return field < 0 ? std::string_view() : Trim(fields_[field]);
}

Status CsvReader::FieldError(int slot, std::string_view message) const {
  return InvalidArgumentError(path_ + ":" + std::to_string(line_number_) + ": column '" +
                              std::string(ColumnName(slot)) + "': " + std::string(message));
}

Status CsvReader::LineError(std::string_view message) const {
  return InvalidArgumentError(path_ + ":" + std::to_string(line_number_) + ": " +
                              std::string(message));
}

Status CsvReader::RequiredText(int slot, std::string_view* out) const {
  *out = Field(slot);
  if (out->empty()) return FieldError(slot, "empty field (the column is required)");
  return Status::Ok();
}

Status CsvReader::RequiredDouble(int slot, double* out) const {
  std::string_view text;
  RL_RETURN_IF_ERROR(RequiredText(slot, &text));
  if (!ParseFiniteDouble(text, out)) {
    double any = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), any);
    const bool non_finite = ec == std::errc() && ptr == text.data() + text.size();
    return FieldError(slot, Quote(text) + (non_finite ? " is not a finite number"
                                                      : " is not a number"));
  }
  return Status::Ok();
}

Status CsvReader::OptionalDouble(int slot, std::optional<double>* out) const {
  if (Field(slot).empty()) {
    out->reset();
    return Status::Ok();
  }
  double value = 0.0;
  RL_RETURN_IF_ERROR(RequiredDouble(slot, &value));
  *out = value;
  return Status::Ok();
}

Status CsvReader::RequiredInt(int slot, int64_t* out) const {
  std::string_view text;
  RL_RETURN_IF_ERROR(RequiredText(slot, &text));
  if (!ParseInt64(text, out)) return FieldError(slot, Quote(text) + " is not an integer");
  return Status::Ok();
}

Status CsvReader::OptionalInt(int slot, std::optional<int64_t>* out) const {
  if (Field(slot).empty()) {
    out->reset();
    return Status::Ok();
  }
  int64_t value = 0;
  RL_RETURN_IF_ERROR(RequiredInt(slot, &value));
  *out = value;
  return Status::Ok();
}

std::vector<std::string> CsvReader::PresentOptionalColumns() const {
  std::vector<std::string> present;
  const int num_required = static_cast<int>(columns_.required.size());
  for (int slot = num_required; slot < columns_.num_slots(); ++slot) {
    if (HasColumn(slot)) present.emplace_back(ColumnName(slot));
  }
  return present;
}

}  // namespace rl::io
