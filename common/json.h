#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/status.h"

namespace rl::json {

// A JSON value (RFC 8259). Objects keep their key order, so a file read and written again
// keeps its layout. Numbers are doubles (exact for integers up to 2^53).
class Value {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  using Array = std::vector<Value>;
  using Object = std::vector<std::pair<std::string, Value>>;

  Value() = default;
  Value(std::nullptr_t) {}                                   // NOLINT: implicit by design.
  Value(bool b) : type_(Type::kBool), bool_(b) {}            // NOLINT
  Value(double d) : type_(Type::kNumber), number_(d) {}      // NOLINT
  Value(int i) : type_(Type::kNumber), number_(i) {}         // NOLINT
  Value(int64_t i) : type_(Type::kNumber), number_(static_cast<double>(i)) {}  // NOLINT
  Value(const char* s) : type_(Type::kString), string_(s) {}                  // NOLINT
  Value(std::string s) : type_(Type::kString), string_(std::move(s)) {}       // NOLINT
  Value(std::string_view s) : type_(Type::kString), string_(s) {}             // NOLINT
  Value(Array a) : type_(Type::kArray), array_(std::move(a)) {}               // NOLINT
  Value(Object o) : type_(Type::kObject), object_(std::move(o)) {}            // NOLINT

  static Value MakeArray() { return Value(Array{}); }
  static Value MakeObject() { return Value(Object{}); }

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool is_bool() const { return type_ == Type::kBool; }
  bool is_number() const { return type_ == Type::kNumber; }
  bool is_string() const { return type_ == Type::kString; }
  bool is_array() const { return type_ == Type::kArray; }
  bool is_object() const { return type_ == Type::kObject; }

  // Accessors check the type (a wrong type is a bug in the caller: validate first).
  bool as_bool() const { RL_CHECK(is_bool()); return bool_; }
  double as_number() const { RL_CHECK(is_number()); return number_; }
  const std::string& as_string() const { RL_CHECK(is_string()); return string_; }
  const Array& as_array() const { RL_CHECK(is_array()); return array_; }
  Array& as_array() { RL_CHECK(is_array()); return array_; }
  const Object& as_object() const { RL_CHECK(is_object()); return object_; }
  Object& as_object() { RL_CHECK(is_object()); return object_; }

  // The member `key` of an object, or nullptr when absent or when this is not an object.
  const Value* Find(std::string_view key) const;
  Value* Find(std::string_view key);
  // Insert-or-get a member; turns a null value into an object.
  Value& operator[](std::string_view key);
  // Appends to an array; turns a null value into an array.
  void push_back(Value v);
  size_t size() const;

  friend bool operator==(const Value& a, const Value& b);
  friend bool operator!=(const Value& a, const Value& b) { return !(a == b); }

 private:
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string string_;
  Array array_;
  Object object_;
};

const char* TypeName(Value::Type t);

// Parses a JSON document. Errors say where: "line L, column C: what was expected".
// Nesting deeper than 512 levels is rejected (no stack exhaustion on hostile input).
StatusOr<Value> Parse(std::string_view text);

// Where a piece of a larger text starts in it (1-based line and column in bytes, 0-based byte
// offset), so that errors in the piece name the position in the whole file.
struct TextOrigin {
  int64_t line = 1;
  int64_t column = 1;
  int64_t byte_offset = 0;
};
// Parses `text`, a JSON value taken out of a larger text at `origin` (a streaming reader hands
// one element at a time). Errors say "line L, column C (byte B): what" in the larger text.
StatusOr<Value> Parse(std::string_view text, const TextOrigin& origin);

// Writes a JSON document; indent < 0 gives compact output, otherwise pretty-printed with that
// many spaces. Numbers use the shortest text that reads back to the same double; NaN and
// infinity, which JSON cannot hold, are written as null.
std::string Serialize(const Value& value, int indent = -1);

// Appends `s` as a JSON string literal (with quotes) to `out`.
void AppendQuoted(std::string_view s, std::string* out);
// Appends the shortest round-trip text of a finite double (no exponent for ordinary values).
void AppendNumber(double d, std::string* out);

// Typed member access with messages that name the member, for validating documents.
StatusOr<double> GetNumber(const Value& object, std::string_view key);
StatusOr<std::string> GetString(const Value& object, std::string_view key);

}  // namespace rl::json
