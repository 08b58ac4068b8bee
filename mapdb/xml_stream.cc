#include "mapdb/xml_stream.h"

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <cstdlib>

namespace rl::mapdb {
namespace {

bool IsSpace(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

// XML 1.0 names, restricted to ASCII plus any non-ASCII character (validated as UTF-8 by the
// reader): OSM names are ASCII.
bool IsNameStart(int c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || c == ':' || c >= 0x80;
}
bool IsNameChar(int c) { return IsNameStart(c) || (c >= '0' && c <= '9') || c == '-' || c == '.'; }

std::string Describe(int c) {
  if (c >= 0x20 && c < 0x7F) return std::string("'") + static_cast<char>(c) + "'";
  char hex[16];
  std::snprintf(hex, sizeof(hex), "byte 0x%02X", c & 0xFF);
  return hex;
}

void AppendUtf8(uint32_t cp, std::string* out) {
  if (cp < 0x80) {
    out->push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out->push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out->push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out->push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

// An XML 1.0 Char (production [2]).
bool IsXmlChar(uint32_t cp) {
  return cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
         (cp >= 0xE000 && cp <= 0xFFFD) || (cp >= 0x10000 && cp <= 0x10FFFF);
}

}  // namespace

std::string XmlPosition::ToString() const {
  return "line " + std::to_string(line) + ", column " + std::to_string(column) + " (byte " +
         std::to_string(byte) + ")";
}

const std::string* XmlTag::Find(std::string_view attribute) const {
  for (const XmlAttribute& a : attributes) {
    if (a.name == attribute) return &a.value;
  }
  return nullptr;
}

XmlPullReader::XmlPullReader(XmlInput input, XmlReadOptions options)
    : source_(std::move(input)), options_(options) {}

XmlPullReader::~XmlPullReader() = default;

Status XmlPullReader::Open() {
  opened_ = true;
  return source_.Open();
}

bool XmlPullReader::Fill() {
  if (eof_ || !bad_.empty()) return false;
  if (pos_ > 0) {  // Consumed bytes go; an incomplete UTF-8 sequence at the end stays.
    buf_.erase(0, pos_);
    limit_ -= pos_;
    if (utf8_pending_ > 0) utf8_lead_ -= pos_;
    pos_ = 0;
  }
  const size_t old_size = buf_.size();
  const size_t n = source_.Append(options_.chunk_bytes, &buf_);
  if (n == 0) {
    eof_ = true;
    if (utf8_pending_ > 0) {
      limit_ = utf8_lead_;
      bad_ = "the file ends inside a UTF-8 sequence (truncated?)";
    }
    return false;
  }
  ValidateNewBytes(old_size);
  return true;
}

// UTF-8 (RFC 3629, Table 3-7 of the Unicode standard: no overlong forms, no surrogates, at most
// U+10FFFF) and the XML Char production for ASCII. The bytes before limit_ are checked.
void XmlPullReader::ValidateNewBytes(size_t from) {
  for (size_t i = from; i < buf_.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(buf_[i]);
    if (utf8_pending_ > 0) {
      if (c < utf8_lo_ || c > utf8_hi_) {
        limit_ = utf8_lead_;
        bad_ = "invalid UTF-8 sequence (the file is not UTF-8?)";
        return;
      }
      --utf8_pending_;
      utf8_lo_ = 0x80;
      utf8_hi_ = 0xBF;
      continue;
    }
    if (c < 0x80) {
      if (c < 0x20 && !IsSpace(c)) {
        limit_ = i;
        bad_ = "control character " + Describe(c) + " (not allowed in XML)";
        return;
      }
      continue;
    }
    utf8_lead_ = i;
    utf8_lo_ = 0x80;
    utf8_hi_ = 0xBF;
    if (c >= 0xC2 && c <= 0xDF) {
      utf8_pending_ = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      utf8_pending_ = 2;
      if (c == 0xE0) utf8_lo_ = 0xA0;
      if (c == 0xED) utf8_hi_ = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      utf8_pending_ = 3;
      if (c == 0xF0) utf8_lo_ = 0x90;
      if (c == 0xF4) utf8_hi_ = 0x8F;
    } else {
      limit_ = i;
      bad_ = "invalid UTF-8 " + Describe(c) + " (the file is not UTF-8?)";
      return;
    }
  }
  limit_ = utf8_pending_ > 0 ? utf8_lead_ : buf_.size();
}

int XmlPullReader::Peek() {
  while (pos_ >= limit_) {
    if (!Fill()) return -1;
  }
  return static_cast<unsigned char>(buf_[pos_]);
}

bool XmlPullReader::LookingAt(std::string_view s) {
  while (limit_ - pos_ < s.size()) {
    if (!Fill()) return false;
  }
  return std::string_view(buf_).substr(pos_, s.size()) == s;
}

void XmlPullReader::Take() {
  const char c = buf_[pos_++];
  ++at_.byte;
  if (c == '\n') {
    ++at_.line;
    at_.column = 1;
  } else {
    ++at_.column;
  }
}

void XmlPullReader::TakeN(size_t n) {
  for (size_t i = 0; i < n; ++i) Take();
}

void XmlPullReader::SkipSpace() {
  while (IsSpace(Peek())) Take();
}

Status XmlPullReader::Error(const XmlPosition& where, const std::string& what) const {
  return InvalidArgumentError(where.ToString() + ": " + what);
}

// The data ended (Peek() < 0) inside something that started at `started`: a read error, a bad
// byte, or the end of the file.
Status XmlPullReader::EndError(const XmlPosition& started, const std::string& inside) {
  if (!source_.status().ok()) return source_.status();
  if (!bad_.empty()) return Error(at_, bad_);
  return DataLossError(at_.ToString() + ": the file ends inside " + inside + " that starts at " +
                       started.ToString() + " (truncated?)");
}

Status XmlPullReader::SkipUntil(std::string_view terminator, const XmlPosition& started,
                                const char* what) {
  while (true) {
    const int c = Peek();
    if (c < 0) return EndError(started, what);
    if (c == terminator[0] && LookingAt(terminator)) {
      TakeN(terminator.size());
      return Status::Ok();
    }
    Take();
  }
}

Status XmlPullReader::ReadName(std::string* name) {
  name->clear();
  while (IsNameChar(Peek())) {
    // A run of name bytes in one go (they hold no line feed).
    size_t end = pos_;
    while (end < limit_ && IsNameChar(static_cast<unsigned char>(buf_[end]))) ++end;
    name->append(buf_, pos_, end - pos_);
    at_.byte += static_cast<int64_t>(end - pos_);
    at_.column += static_cast<int64_t>(end - pos_);
    pos_ = end;
  }
  return Status::Ok();
}

// At '&' in an attribute value (section 4.1 of XML 1.0: the predefined entities and character
// references; a DOCTYPE's own entities are not supported).
Status XmlPullReader::ReadEntity(std::string* out) {
  const XmlPosition start = at_;
  Take();  // '&'
  std::string ent;
  int c = Peek();
  while (c >= 0 && c != ';' && (IsNameChar(c) || c == '#') && ent.size() < 12) {
    ent.push_back(static_cast<char>(c));
    Take();
    c = Peek();
  }
  if (c != ';') {
    if (c < 0) return EndError(start, "the entity");
    return Error(start, "bad entity: '&' is not followed by a name and ';' (a literal '&' is "
                        "written &amp;)");
  }
  Take();  // ';'
  if (ent == "amp") *out += '&';
  else if (ent == "lt") *out += '<';
  else if (ent == "gt") *out += '>';
  else if (ent == "quot") *out += '"';
  else if (ent == "apos") *out += '\'';
  else if (!ent.empty() && ent[0] == '#') {
    const bool hex = ent.size() > 1 && ent[1] == 'x';
    const std::string digits = ent.substr(hex ? 2 : 1);
    bool ok = !digits.empty() && digits.size() <= 8;
    for (char d : digits) {
      ok = ok && (hex ? std::isxdigit(static_cast<unsigned char>(d)) != 0 : (d >= '0' && d <= '9'));
    }
    const unsigned long cp = ok ? std::strtoul(digits.c_str(), nullptr, hex ? 16 : 10) : 0;
    if (!ok || cp > 0x10FFFF || !IsXmlChar(static_cast<uint32_t>(cp))) {
      return Error(start, "bad character reference &" + ent + "; (not a character XML allows)");
    }
    AppendUtf8(static_cast<uint32_t>(cp), out);
  } else {
    return Error(start, "unknown entity &" + ent + "; (XML has &amp; &lt; &gt; &quot; &apos; and "
                        "character references)");
  }
  return Status::Ok();
}

Status XmlPullReader::ReadAttributeValue(const XmlAttribute& a, std::string* value) {
  const XmlPosition start = at_;
  const char quote = buf_[pos_];
  Take();
  value->clear();
  while (true) {
    const int c = Peek();
    if (c < 0) return EndError(start, "the value of attribute '" + a.name + "'");
    if (c == quote) {
      Take();
      return Status::Ok();
    }
    if (c == '<') {
      return Error(at_, "'<' in the value of attribute '" + a.name + "' that starts at " +
                            start.ToString() + " (an unterminated value?)");
    }
    if (c == '&') {
      RL_RETURN_IF_ERROR(ReadEntity(value));
    } else if (c == '\n') {
      value->push_back('\n');
      Take();
    } else {
      // A run of plain bytes in one go.
      size_t end = pos_;
      while (end < limit_) {
        const char d = buf_[end];
        if (d == quote || d == '<' || d == '&' || d == '\n') break;
        ++end;
      }
      value->append(buf_, pos_, end - pos_);
      at_.byte += static_cast<int64_t>(end - pos_);
      at_.column += static_cast<int64_t>(end - pos_);
      pos_ = end;
    }
    if (static_cast<size_t>(at_.byte) - tag_start_byte_ > options_.max_tag_bytes) {
      return Error(start, "the value of attribute '" + a.name + "' makes its tag longer than " +
                              std::to_string(options_.max_tag_bytes) + " bytes");
    }
  }
}

// At '<' of a start or end tag (sections 3.1 of XML 1.0).
Status XmlPullReader::ReadTag(XmlTag* tag) {
  tag->kind = XmlTag::Kind::kStart;
  tag->attributes.clear();
  tag->self_closing = false;
  tag->at = at_;
  tag_start_byte_ = static_cast<size_t>(at_.byte);
  Take();  // '<'
  if (Peek() == '/') {
    tag->kind = XmlTag::Kind::kEnd;
    Take();
  }
  const bool end_tag = tag->kind == XmlTag::Kind::kEnd;
  if (Peek() < 0) return EndError(tag->at, "a tag");
  if (!IsNameStart(Peek())) {
    return Error(at_, "expected an element name after '<', found " + Describe(Peek()));
  }
  RL_RETURN_IF_ERROR(ReadName(&tag->name));
  const std::string what = (end_tag ? "the end tag </" : "the tag <") + tag->name + ">";
  while (true) {
    const int64_t before_space = at_.byte;
    SkipSpace();
    int c = Peek();
    if (c < 0) return EndError(tag->at, what);
    if (c == '>') {
      Take();
      return Status::Ok();
    }
    if (c == '/' && !end_tag) {
      Take();
      c = Peek();
      if (c < 0) return EndError(tag->at, what);
      if (c != '>') return Error(at_, "expected '>' after '/' in " + what + ", found " + Describe(c));
      Take();
      tag->self_closing = true;
      return Status::Ok();
    }
    if (end_tag) return Error(at_, "unexpected " + Describe(c) + " in " + what);
    if (!IsNameStart(c)) return Error(at_, "unexpected " + Describe(c) + " in " + what);
    if (at_.byte == before_space) {
      return Error(at_, "expected white space before the attribute in " + what);
    }
    const XmlPosition attribute_at = at_;
    XmlAttribute a;
    RL_RETURN_IF_ERROR(ReadName(&a.name));
    SkipSpace();
    c = Peek();
    if (c < 0) return EndError(tag->at, what);
    if (c != '=') return Error(at_, "attribute '" + a.name + "' of " + what + " has no value");
    Take();
    SkipSpace();
    c = Peek();
    if (c < 0) return EndError(tag->at, what);
    if (c != '"' && c != '\'') {
      return Error(at_, "the value of attribute '" + a.name + "' of " + what + " is not quoted");
    }
    RL_RETURN_IF_ERROR(ReadAttributeValue(a, &a.value));
    if (tag->Find(a.name) != nullptr) {
      return Error(attribute_at, "attribute '" + a.name + "' appears twice in " + what);
    }
    tag->attributes.push_back(std::move(a));
  }
}

StatusOr<bool> XmlPullReader::Next(XmlTag* tag) {
  if (!opened_) {
    RL_RETURN_IF_ERROR(Open());
    if (LookingAt("\xEF\xBB\xBF")) TakeN(3);  // UTF-8 byte order mark.
  }
  if (done_) return false;
  while (true) {
    int c = Peek();
    while (c >= 0 && c != '<') {
      if (open_.empty() && !IsSpace(c)) {
        return Error(at_, std::string("unexpected ") + Describe(c) + " " +
                              (seen_root_ ? "after the root element" : "before the root element"));
      }
      Take();
      c = Peek();
    }
    if (c < 0) {
      if (!source_.status().ok()) return source_.status();
      if (!bad_.empty()) return Error(at_, bad_);
      if (!open_.empty()) {
        return DataLossError(at_.ToString() + ": the file ends inside <" + open_.back().name +
                             "> that starts at " + open_.back().at.ToString() + " (truncated?)");
      }
      if (!seen_root_) {
        return InvalidArgumentError(at_.ToString() + ": no root element (an empty file?)");
      }
      done_ = true;
      return false;
    }
    const XmlPosition start = at_;
    if (LookingAt("<!--")) {
      TakeN(4);
      RL_RETURN_IF_ERROR(SkipUntil("-->", start, "a comment"));
    } else if (LookingAt("<![CDATA[")) {
      if (open_.empty()) return Error(start, "a CDATA section outside the root element");
      TakeN(9);
      RL_RETURN_IF_ERROR(SkipUntil("]]>", start, "a CDATA section"));
    } else if (LookingAt("<?")) {
      TakeN(2);
      RL_RETURN_IF_ERROR(SkipUntil("?>", start, "a processing instruction"));
    } else if (LookingAt("<!")) {
      // <!DOCTYPE ...>, with an internal subset in brackets.
      TakeN(2);
      int depth = 0;
      while (true) {
        c = Peek();
        if (c < 0) return EndError(start, "a declaration");
        Take();
        if (c == '[') ++depth;
        if (c == ']') --depth;
        if (c == '>' && depth <= 0) break;
      }
    } else {
      RL_RETURN_IF_ERROR(ReadTag(tag));
      if (tag->kind == XmlTag::Kind::kEnd) {
        if (open_.empty() || open_.back().name != tag->name) {
          return Error(tag->at, "end tag </" + tag->name + "> does not match " +
                                    (open_.empty() ? std::string("any open element")
                                                   : "<" + open_.back().name + "> that starts at " +
                                                         open_.back().at.ToString()));
        }
        open_.pop_back();
        return true;
      }
      if (open_.empty()) {
        if (seen_root_) return Error(tag->at, "a second root element <" + tag->name + ">");
        seen_root_ = true;
      }
      if (!tag->self_closing) open_.push_back(Open_{tag->name, tag->at});
      return true;
    }
  }
}

}  // namespace rl::mapdb
