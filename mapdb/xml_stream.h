#pragma once

// A pull reader of XML 1.0 tags for map import (OSM XML, Lanelet2): no XML library is
// available here. It reads the file in chunks and hands out one start or end tag at a time with
// its attributes, so memory is one chunk plus the current tag, whatever the file size.
//
// What it reads: a prolog, comments, CDATA sections, processing instructions and a DOCTYPE
// (all read past), start, end and self-closing tags with single- or double-quoted attributes,
// the five named entities and numeric character references in attribute values. Text between
// tags is read past (OSM keeps its data in attributes). It checks well-formedness as far as
// this subset goes: one root element, end tags that match, no text or second element after the
// root, attributes once per tag, every byte valid UTF-8 and no control characters other than
// tab, line feed and carriage return. Not supported: entities declared in a DOCTYPE, encodings
// other than UTF-8. Errors say where: "line L, column C (byte B): what" (columns count bytes,
// from 1); a cut file is a DataLoss error naming the element it ends in.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "mapdb/chunked_input.h"

namespace rl::mapdb {

// The document: a file read in chunks, or a text already in memory (read in chunks as well).
using XmlInput = DocumentInput;

struct XmlPosition {
  int64_t line = 1;     // From 1.
  int64_t column = 1;   // Bytes from the line start, from 1.
  int64_t byte = 0;     // Offset in the file, from 0.
  std::string ToString() const;  // "line 3, column 7 (byte 80)"
};

struct XmlAttribute {
  std::string name;
  std::string value;    // Entities and character references replaced (UTF-8).
};

struct XmlTag {
  enum class Kind { kStart, kEnd };
  Kind kind = Kind::kStart;
  std::string name;
  std::vector<XmlAttribute> attributes;  // Start tags only, in document order.
  bool self_closing = false;             // <name .../>: no end tag follows.
  XmlPosition at;                        // Of the '<'.
  const std::string* Find(std::string_view attribute) const;  // nullptr when absent.
};

struct XmlReadOptions {
  // Bytes read from the file at a time; the reader holds one chunk plus the tag that spans its
  // end. Larger chunks make fewer read calls.
  size_t chunk_bytes = size_t{1} << 20;
  // A longer tag is an error: a bound on memory for a file that is not what it claims to be
  // (the longest OSM tag is a few hundred bytes; a tag value may be at most 255 characters).
  size_t max_tag_bytes = size_t{16} << 20;
};

class XmlPullReader {
 public:
  XmlPullReader(XmlInput input, XmlReadOptions options);
  ~XmlPullReader();
  XmlPullReader(const XmlPullReader&) = delete;
  XmlPullReader& operator=(const XmlPullReader&) = delete;

  // The next tag, in document order; false after the root element's end tag and the rest of
  // the file (comments, white space) were read. The first call opens the file. `tag` is reused
  // (its strings keep their capacity).
  StatusOr<bool> Next(XmlTag* tag);

  int64_t bytes_read() const { return at_.byte; }   // Consumed by the tokenizer.
  int64_t bytes_total() const { return source_.bytes_total(); }  // File size (0 until opened).
  XmlPosition position() const { return at_; }

 private:
  Status Open();
  bool Fill();                       // One more chunk into buf_; false at the end.
  void ValidateNewBytes(size_t from);
  int Peek();                        // The next byte, or -1 at the end (or a bad byte).
  bool LookingAt(std::string_view s);
  void Take();                       // Consumes one byte.
  void TakeN(size_t n);
  void SkipSpace();
  Status Error(const XmlPosition& where, const std::string& what) const;
  Status EndError(const XmlPosition& started, const std::string& inside);
  Status SkipUntil(std::string_view terminator, const XmlPosition& started, const char* what);
  Status ReadName(std::string* name);
  Status ReadAttributeValue(const XmlAttribute& a, std::string* value);
  Status ReadEntity(std::string* out);
  Status ReadTag(XmlTag* tag);

  ChunkedSource source_;
  XmlReadOptions options_;
  bool opened_ = false;
  bool eof_ = false;
  std::string buf_;                  // Unconsumed bytes: buf_[pos_..].
  size_t pos_ = 0;
  // Bytes before limit_ are valid; a bad byte (or an incomplete UTF-8 sequence at the end) sits
  // at limit_ and bad_ says what it is. Without one, limit_ == buf_.size().
  size_t limit_ = 0;
  std::string bad_;
  int utf8_pending_ = 0;             // Continuation bytes still expected by the validator.
  unsigned char utf8_lo_ = 0x80, utf8_hi_ = 0xBF;  // Range of the next continuation byte.
  size_t utf8_lead_ = 0;             // Index in buf_ of the pending sequence's lead byte.
  XmlPosition at_;                   // Of buf_[pos_].
  struct Open_ {
    std::string name;
    XmlPosition at;
  };
  std::vector<Open_> open_;          // Open elements.
  bool seen_root_ = false;
  bool done_ = false;
  size_t tag_start_byte_ = 0;
};

}  // namespace rl::mapdb
