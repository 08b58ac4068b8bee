#include "common/json.h"

#include <charconv>
#include <cmath>
#include <cstring>

namespace rl::json {
namespace {

constexpr int kMaxDepth = 512;

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}
  Parser(std::string_view text, const TextOrigin& origin)
      : text_(text), origin_(origin), with_byte_offset_(true) {}

  StatusOr<Value> ParseDocument() {
    SkipWhitespace();
    Value v;
    RL_RETURN_IF_ERROR(ParseValue(0, &v));
    SkipWhitespace();
    if (pos_ != text_.size()) return Error("unexpected text after the JSON document");
    return v;
  }

 private:
  Status Error(const std::string& what) const {
    int64_t line = origin_.line, column = origin_.column;
    for (size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string where = "line " + std::to_string(line) + ", column " + std::to_string(column);
    if (with_byte_offset_) {
      where += " (byte " + std::to_string(origin_.byte_offset + static_cast<int64_t>(pos_)) + ")";
    }
    return InvalidArgumentError(where + ": " + what);
  }

  void SkipWhitespace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
        ++pos_;
      } else {
        break;
      }
    }
  }

  bool Consume(std::string_view literal) {
    if (text_.substr(pos_, literal.size()) == literal) {
      pos_ += literal.size();
      return true;
    }
    return false;
  }

  Status ParseValue(int depth, Value* out) {
    if (depth > kMaxDepth) return Error("nesting deeper than 512 levels");
    if (pos_ >= text_.size()) return Error("unexpected end of input, expected a value");
    const char c = text_[pos_];
    switch (c) {
      case '{': return ParseObject(depth, out);
      case '[': return ParseArray(depth, out);
      case '"': {
        std::string s;
        RL_RETURN_IF_ERROR(ParseString(&s));
        *out = Value(std::move(s));
        return Status::Ok();
      }
      case 't':
        if (Consume("true")) { *out = Value(true); return Status::Ok(); }
        break;
      case 'f':
        if (Consume("false")) { *out = Value(false); return Status::Ok(); }
        break;
      case 'n':
        if (Consume("null")) { *out = Value(); return Status::Ok(); }
        break;
      default:
        if (c == '-' || (c >= '0' && c <= '9')) return ParseNumber(out);
    }
    return Error(std::string("unexpected character '") + c + "', expected a value");
  }

  Status ParseNumber(Value* out) {
    const size_t start = pos_;
    if (text_[pos_] == '-') ++pos_;
    auto digits = [&] {
      const size_t s = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - s;
    };
    if (digits() == 0) return Error("a number needs digits");
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) return Error("a number needs digits after '.'");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (digits() == 0) return Error("a number needs digits in its exponent");
    }
    double d = 0.0;
    const auto res = std::from_chars(text_.data() + start, text_.data() + pos_, d);
    if (res.ec == std::errc::result_out_of_range) {
      pos_ = start;
      return Error("number out of the range of a double");
    }
    if (res.ec != std::errc()) {
      pos_ = start;
      return Error("malformed number");
    }
    *out = Value(d);
    return Status::Ok();
  }

  static void AppendUtf8(uint32_t cp, std::string* s) {
    if (cp < 0x80) {
      s->push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      s->push_back(static_cast<char>(0xC0 | (cp >> 6)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      s->push_back(static_cast<char>(0xE0 | (cp >> 12)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      s->push_back(static_cast<char>(0xF0 | (cp >> 18)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }

  Status ParseHex4(uint32_t* cp) {
    if (pos_ + 4 > text_.size()) return Error("truncated \\u escape");
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9') v |= h - '0';
      else if (h >= 'a' && h <= 'f') v |= h - 'a' + 10;
      else if (h >= 'A' && h <= 'F') v |= h - 'A' + 10;
      else return Error("bad hex digit in \\u escape");
    }
    *cp = v;
    return Status::Ok();
  }

  Status ParseString(std::string* out) {
    ++pos_;  // Opening quote.
    while (true) {
      const size_t run_start = pos_;
      while (pos_ < text_.size() && text_[pos_] != '"' && text_[pos_] != '\\' &&
             static_cast<unsigned char>(text_[pos_]) >= 0x20) {
        ++pos_;
      }
      out->append(text_.data() + run_start, pos_ - run_start);
      if (pos_ >= text_.size()) return Error("unterminated string");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        return Status::Ok();
      }
      if (c != '\\') return Error("control character in string");
      ++pos_;
      if (pos_ >= text_.size()) return Error("unterminated escape");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          uint32_t cp = 0;
          RL_RETURN_IF_ERROR(ParseHex4(&cp));
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            uint32_t low = 0;
            if (!Consume("\\u")) return Error("unpaired UTF-16 surrogate");
            RL_RETURN_IF_ERROR(ParseHex4(&low));
            if (low < 0xDC00 || low > 0xDFFF) return Error("bad UTF-16 low surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
          }
          AppendUtf8(cp, out);
          break;
        }
        default:
          return Error(std::string("unknown escape '\\") + e + "'");
      }
    }
  }

  Status ParseArray(int depth, Value* out) {
    ++pos_;
    Value::Array arr;
    SkipWhitespace();
    if (pos_ < text_.size() && text_[pos_] == ']') {
      ++pos_;
      *out = Value(std::move(arr));
      return Status::Ok();
    }
    while (true) {
      SkipWhitespace();
      Value v;
      RL_RETURN_IF_ERROR(ParseValue(depth + 1, &v));
      arr.push_back(std::move(v));
      SkipWhitespace();
      if (pos_ >= text_.size()) return Error("unterminated array, expected ',' or ']'");
      if (text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (text_[pos_] == ']') {
        ++pos_;
        *out = Value(std::move(arr));
        return Status::Ok();
      }
      return Error("expected ',' or ']' in array");
    }
  }

  Status ParseObject(int depth, Value* out) {
    ++pos_;
    Value::Object obj;
    SkipWhitespace();
    if (pos_ < text_.size() && text_[pos_] == '}') {
      ++pos_;
      *out = Value(std::move(obj));
      return Status::Ok();
    }
    while (true) {
      SkipWhitespace();
      if (pos_ >= text_.size() || text_[pos_] != '"') return Error("expected a member name string");
      std::string key;
      RL_RETURN_IF_ERROR(ParseString(&key));
      SkipWhitespace();
      if (pos_ >= text_.size() || text_[pos_] != ':') return Error("expected ':' after member name");
      ++pos_;
      SkipWhitespace();
      Value v;
      RL_RETURN_IF_ERROR(ParseValue(depth + 1, &v));
      obj.emplace_back(std::move(key), std::move(v));
      SkipWhitespace();
      if (pos_ >= text_.size()) return Error("unterminated object, expected ',' or '}'");
      if (text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (text_[pos_] == '}') {
        ++pos_;
        *out = Value(std::move(obj));
        return Status::Ok();
      }
      return Error("expected ',' or '}' in object");
    }
  }

  std::string_view text_;
  TextOrigin origin_;
  bool with_byte_offset_ = false;
  size_t pos_ = 0;
};

void Newline(int indent, int depth, std::string* out) {
  if (indent < 0) return;
  out->push_back('\n');
  out->append(static_cast<size_t>(indent * depth), ' ');
}

void SerializeInto(const Value& v, int indent, int depth, std::string* out) {
  switch (v.type()) {
    case Value::Type::kNull: out->append("null"); return;
    case Value::Type::kBool: out->append(v.as_bool() ? "true" : "false"); return;
    case Value::Type::kNumber: AppendNumber(v.as_number(), out); return;
    case Value::Type::kString: AppendQuoted(v.as_string(), out); return;
    case Value::Type::kArray: {
      const auto& arr = v.as_array();
      out->push_back('[');
      for (size_t i = 0; i < arr.size(); ++i) {
        if (i > 0) out->push_back(',');
        Newline(indent, depth + 1, out);
        SerializeInto(arr[i], indent, depth + 1, out);
      }
      if (!arr.empty()) Newline(indent, depth, out);
      out->push_back(']');
      return;
    }
    case Value::Type::kObject: {
      const auto& obj = v.as_object();
      out->push_back('{');
      for (size_t i = 0; i < obj.size(); ++i) {
        if (i > 0) out->push_back(',');
        Newline(indent, depth + 1, out);
        AppendQuoted(obj[i].first, out);
        out->push_back(':');
        if (indent >= 0) out->push_back(' ');
        SerializeInto(obj[i].second, indent, depth + 1, out);
      }
      if (!obj.empty()) Newline(indent, depth, out);
      out->push_back('}');
      return;
    }
  }
}

}  // namespace

const char* TypeName(Value::Type t) {
  switch (t) {
    case Value::Type::kNull: return "null";
    case Value::Type::kBool: return "boolean";
    case Value::Type::kNumber: return "number";
    case Value::Type::kString: return "string";
    case Value::Type::kArray: return "array";
    case Value::Type::kObject: return "object";
  }
  return "unknown";
}

const Value* Value::Find(std::string_view key) const {
  if (type_ != Type::kObject) return nullptr;
  for (const auto& [k, v] : object_) {
    if (k == key) return &v;
  }
  return nullptr;
}

Value* Value::Find(std::string_view key) {
  return const_cast<Value*>(static_cast<const Value*>(this)->Find(key));
}

Value& Value::operator[](std::string_view key) {
  if (type_ == Type::kNull) type_ = Type::kObject;
  RL_CHECK(type_ == Type::kObject);
  if (Value* v = Find(key)) return *v;
  object_.emplace_back(std::string(key), Value());
  return object_.back().second;
}

void Value::push_back(Value v) {
  if (type_ == Type::kNull) type_ = Type::kArray;
  RL_CHECK(type_ == Type::kArray);
  array_.push_back(std::move(v));
}

size_t Value::size() const {
  if (type_ == Type::kArray) return array_.size();
  if (type_ == Type::kObject) return object_.size();
  return 0;
}

bool operator==(const Value& a, const Value& b) {
  if (a.type_ != b.type_) return false;
  switch (a.type_) {
    case Value::Type::kNull: return true;
    case Value::Type::kBool: return a.bool_ == b.bool_;
    case Value::Type::kNumber: return a.number_ == b.number_;
    case Value::Type::kString: return a.string_ == b.string_;
    case Value::Type::kArray: return a.array_ == b.array_;
    case Value::Type::kObject: return a.object_ == b.object_;
  }
  return false;
}

StatusOr<Value> Parse(std::string_view text) { return Parser(text).ParseDocument(); }

StatusOr<Value> Parse(std::string_view text, const TextOrigin& origin) {
  return Parser(text, origin).ParseDocument();
}

std::string Serialize(const Value& value, int indent) {
  std::string out;
  SerializeInto(value, indent, 0, &out);
  return out;
}

void AppendQuoted(std::string_view s, std::string* out) {
  out->push_back('"');
  for (const char c : s) {
    switch (c) {
      case '"': out->append("\\\""); break;
      case '\\': out->append("\\\\"); break;
      case '\n': out->append("\\n"); break;
      case '\r': out->append("\\r"); break;
      case '\t': out->append("\\t"); break;
      case '\b': out->append("\\b"); break;
      case '\f': out->append("\\f"); break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", static_cast<unsigned>(c));
          out->append(buf);
        } else {
          out->push_back(c);
        }
    }
  }
  out->push_back('"');
}

void AppendNumber(double d, std::string* out) {
  if (!std::isfinite(d)) {
    out->append("null");
    return;
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), d);
  out->append(buf, res.ptr);
}

StatusOr<double> GetNumber(const Value& object, std::string_view key) {
  const Value* v = object.Find(key);
  if (v == nullptr) return InvalidArgumentError("missing member '" + std::string(key) + "'");
  if (!v->is_number()) {
    return InvalidArgumentError("member '" + std::string(key) + "' is a " + TypeName(v->type()) +
                                ", expected a number");
  }
  return v->as_number();
}

StatusOr<std::string> GetString(const Value& object, std::string_view key) {
  const Value* v = object.Find(key);
  if (v == nullptr) return InvalidArgumentError("missing member '" + std::string(key) + "'");
  if (!v->is_string()) {
    return InvalidArgumentError("member '" + std::string(key) + "' is a " + TypeName(v->type()) +
                                ", expected a string");
  }
  return v->as_string();
}

}  // namespace rl::json
