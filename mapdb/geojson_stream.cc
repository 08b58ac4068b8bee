#include "mapdb/geojson_stream.h"

#include <algorithm>
#include <cstring>

namespace rl::mapdb {
namespace {

constexpr size_t kNotPinned = static_cast<size_t>(-1);

// The reader's state: a window `buf_` onto the file (absolute offset `base_` of its first byte),
// the scan position `pos_` in it, and an optional pin, the start of the value being scanned,
// which the window keeps when it slides. Values are found by a structural scan (strings with
// their escapes, bracket depth), then parsed by json::Parse, which checks their content.
class StreamReader {
 public:
  StreamReader(const GeoJsonInput& input, const GeoJsonReadOptions& options,
               const GeoJsonFeatureFn& on_feature)
      : source_(input), options_(options), on_feature_(on_feature) {}

  Status Run() {
    RL_RETURN_IF_ERROR(Open());
    SkipWhitespace();
    if (Peek() == 0xEF && Consume("\xEF\xBB\xBF")) SkipWhitespace();  // UTF-8 byte order mark.
    if (Peek() < 0) return source_.status().ok() ? ErrorHere("the file is empty") : source_.status();
    if (Peek() != '{') {
      return ErrorHere("not a GeoJSON FeatureCollection: the document is not a JSON object");
    }
    ++pos_;
    SkipWhitespace();
    if (Peek() == '}') {
      ++pos_;
    } else {
      RL_RETURN_IF_ERROR(Members());
    }
    SkipWhitespace();
    if (Peek() >= 0) return ErrorHere("unexpected text after the JSON document");
    if (!source_.status().ok()) return source_.status();
    if (!type_) {
      return InvalidArgumentError("not a GeoJSON FeatureCollection (no \"type\": \"FeatureCollection\")");
    }
    if (!features_seen_) return InvalidArgumentError("FeatureCollection without a 'features' array");
    Progress(/*done=*/true);
    return Status::Ok();
  }

 private:
  Status Open() {
    return source_.Open();
  }

  // Appends the next chunk to the window; false at the end of the input (or a read error,
  // kept in source_.status()).
  bool Fill() {
    if (eof_) return false;
    const size_t keep = pin_ != kNotPinned ? pin_ : pos_;
    if (keep > 0) {
      CountLinesTo(base_ + static_cast<int64_t>(keep));
      buf_.erase(0, keep);
      base_ += static_cast<int64_t>(keep);
      pos_ -= keep;
      if (pin_ != kNotPinned) pin_ -= keep;
    }
    const size_t n = source_.Append(options_.chunk_bytes, &buf_);
    if (n == 0) {
      eof_ = true;
      return false;
    }
    Progress();
    return true;
  }

  void Progress(bool done = false) {
    if (!options_.progress) return;
    options_.progress(GeoJsonReadProgress{source_.bytes_read(), source_.bytes_total(), features_read_, done});
  }

  // The byte at pos_, or -1 at the end of the input.
  int Peek() {
    while (pos_ >= buf_.size()) {
      if (!Fill()) return -1;
    }
    return static_cast<unsigned char>(buf_[pos_]);
  }

  bool Consume(std::string_view literal) {
    while (buf_.size() - pos_ < literal.size()) {
      if (!Fill()) return false;
    }
    if (std::string_view(buf_.data() + pos_, literal.size()) != literal) return false;
    pos_ += literal.size();
    return true;
  }

  void SkipWhitespace() {
    for (int c = Peek(); c == ' ' || c == '\n' || c == '\r' || c == '\t'; c = Peek()) ++pos_;
  }

  // Advances the line count to absolute offset `abs` (inside the window, not before the count).
  void CountLinesTo(int64_t abs) {
    if (abs <= counted_to_) return;
    const char* p = buf_.data() + (counted_to_ - base_);
    const char* end = buf_.data() + (abs - base_);
    while (p < end) {
      const void* nl = std::memchr(p, '\n', static_cast<size_t>(end - p));
      if (nl == nullptr) break;
      p = static_cast<const char*>(nl) + 1;
      ++line_;
      line_start_ = base_ + (p - buf_.data());
    }
    counted_to_ = abs;
  }

  json::TextOrigin Locate(size_t index_in_window) {
    const int64_t abs = base_ + static_cast<int64_t>(index_in_window);
    CountLinesTo(abs);
    return json::TextOrigin{line_, abs - line_start_ + 1, abs};
  }

  static std::string Where(const json::TextOrigin& o) {
    return "line " + std::to_string(o.line) + ", column " + std::to_string(o.column) + " (byte " +
           std::to_string(o.byte_offset) + ")";
  }

  Status ErrorHere(const std::string& what) {
    if (pos_ > buf_.size()) pos_ = buf_.size();
    return InvalidArgumentError(Where(Locate(pos_)) + ": " + what);
  }

  Status Truncated(const std::string& inside) {
    if (!source_.status().ok()) return source_.status();
    pos_ = buf_.size();
    return DataLossError(Where(Locate(pos_)) + ": unexpected end of the file (truncated?) " + inside);
  }

  // From a value's first byte at pos_ to just after its last. False at the end of the input.
  bool ScanValue() {
    const int first = Peek();
    if (first < 0) return false;
    if (first != '{' && first != '[' && first != '"') {  // A number or literal: up to a delimiter.
      while (true) {
        const int c = Peek();
        if (c < 0 || c == ',' || c == ']' || c == '}' || c == ' ' || c == '\n' || c == '\r' ||
            c == '\t') {
          return true;  // The end of the input ends a scalar; the caller sees what follows.
        }
        ++pos_;
      }
    }
    bool in_string = first == '"', escape = false;
    int64_t depth = 0;
    if (in_string) ++pos_;
    while (true) {
      if (pos_ >= buf_.size() && !Fill()) return false;
      const char* p = buf_.data();
      const size_t n = buf_.size();
      size_t i = pos_;
      for (; i < n; ++i) {
        const char c = p[i];
        if (in_string) {
          if (escape) {
            escape = false;
          } else if (c == '\\') {
            escape = true;
          } else if (c == '"') {
            in_string = false;
            if (depth == 0) {
              pos_ = i + 1;
              return true;
            }
          }
        } else if (c == '"') {
          in_string = true;
        } else if (c == '{' || c == '[') {
          ++depth;
        } else if (c == '}' || c == ']') {
          if (--depth == 0) {
            pos_ = i + 1;
            return true;
          }
        }
      }
      pos_ = i;
    }
  }

  // The value at pos_, scanned and parsed; `what` names it in errors.
  StatusOr<json::Value> ReadValue(const std::string& what) {
    if (Peek() < 0) return Truncated("where " + what + " starts");
    pin_ = pos_;
    const json::TextOrigin origin = Locate(pin_);
    if (!ScanValue()) {
      pin_ = kNotPinned;
      return Truncated("inside " + what + " (starts at " + Where(origin) + ")");
    }
    if (pos_ == pin_) {
      pin_ = kNotPinned;
      return ErrorHere("expected a value for " + what);
    }
    StatusOr<json::Value> v =
        json::Parse(std::string_view(buf_.data() + pin_, pos_ - pin_), origin);
    pin_ = kNotPinned;
    if (!v.ok()) return v.status().WithContext(what);
    return v;
  }

  Status Members() {
    while (true) {
      SkipWhitespace();
      const int c = Peek();
      if (c < 0) return Truncated("in the top-level object, expected a member name");
      if (c != '"') return ErrorHere("expected a member name string");
      RL_ASSIGN_OR_RETURN(const json::Value key, ReadValue("a member name"));
      SkipWhitespace();
      if (Peek() < 0) return Truncated("after member '" + key.as_string() + "', expected ':'");
      if (Peek() != ':') return ErrorHere("expected ':' after member name");
      ++pos_;
      SkipWhitespace();
      if (key.as_string() == "features") {
        if (features_seen_) return ErrorHere("a second 'features' member");
        features_seen_ = true;
        if (Peek() < 0) return Truncated("before the 'features' array");
        if (Peek() != '[') return ErrorHere("FeatureCollection member 'features' is not an array");
        RL_RETURN_IF_ERROR(Features());
      } else {
        RL_ASSIGN_OR_RETURN(const json::Value v, ReadValue("member '" + key.as_string() + "'"));
        if (key.as_string() == "type") {
          if (type_seen_) return ErrorHere("a second 'type' member");
          type_seen_ = true;
          if (!v.is_string() || v.as_string() != "FeatureCollection") {
            return InvalidArgumentError("not a GeoJSON FeatureCollection (\"type\" is " +
                                        json::Serialize(v) + ")");
          }
          type_ = true;
        }
      }
      SkipWhitespace();
      const int d = Peek();
      if (d < 0) return Truncated("in the top-level object, expected ',' or '}'");
      ++pos_;
      if (d == '}') return Status::Ok();
      if (d != ',') {
        --pos_;
        return ErrorHere("expected ',' or '}' in the top-level object");
      }
    }
  }

  Status Features() {
    ++pos_;  // '['
    SkipWhitespace();
    if (Peek() == ']') {
      ++pos_;
      return Status::Ok();
    }
    for (size_t index = 0;; ++index) {
      SkipWhitespace();
      const std::string name = "feature " + std::to_string(index);
      if (Peek() < 0) return Truncated("in 'features', expected " + name);
      FeatureLocation location;
      location.index = index;
      location.origin = Locate(pos_);
      StatusOr<json::Value> feature = ReadValue(name);
      if (!feature.ok()) return feature.status();
      ++features_read_;
      const Status st = on_feature_(location, std::move(feature).value());
      if (!st.ok()) return st.WithContext(name + " (" + Where(location.origin) + ")");
      SkipWhitespace();
      const int c = Peek();
      if (c < 0) return Truncated("after " + name + ", expected ',' or ']'");
      if (c == ']') {
        ++pos_;
        return Status::Ok();
      }
      if (c != ',') return ErrorHere("expected ',' or ']' after " + name);
      ++pos_;
    }
  }

  ChunkedSource source_;
  const GeoJsonReadOptions& options_;
  const GeoJsonFeatureFn& on_feature_;
  std::string buf_;
  int64_t base_ = 0;
  size_t pos_ = 0;
  size_t pin_ = kNotPinned;
  bool eof_ = false;
  int64_t counted_to_ = 0, line_ = 1, line_start_ = 0;
  int64_t features_read_ = 0;
  bool type_seen_ = false, type_ = false, features_seen_ = false;
};

}  // namespace

Status ReadGeoJsonFeatures(const GeoJsonInput& input, const GeoJsonReadOptions& options,
                           const GeoJsonFeatureFn& on_feature) {
  return StreamReader(input, options, on_feature).Run();
}

}  // namespace rl::mapdb
