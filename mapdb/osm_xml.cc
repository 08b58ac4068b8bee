#include "mapdb/osm_xml.h"

#include <cstdlib>

namespace rl::mapdb {
namespace {

struct Element {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  bool self_closing = false;
  bool closing = false;  // </name>
  int line = 0;
};

// Streams the elements of a document, one at a time; text between elements is skipped.
class XmlScanner {
 public:
  explicit XmlScanner(std::string_view text) : s_(text) {}

  // Next element; false at the end of the input.
  StatusOr<bool> Next(Element* e) {
    while (true) {
      while (pos_ < s_.size() && s_[pos_] != '<') Advance();
      if (pos_ >= s_.size()) return false;
      const int start_line = line_;
      if (StartsWith("<!--")) {
        const size_t end = s_.find("-->", pos_ + 4);
        if (end == std::string_view::npos) return Error(start_line, "unterminated comment");
        AdvanceTo(end + 3);
        continue;
      }
      if (StartsWith("<![CDATA[")) {
        const size_t end = s_.find("]]>", pos_);
        if (end == std::string_view::npos) return Error(start_line, "unterminated CDATA section");
        AdvanceTo(end + 3);
        continue;
      }
      if (StartsWith("<?") || StartsWith("<!")) {
        const size_t end = s_.find('>', pos_);
        if (end == std::string_view::npos) return Error(start_line, "unterminated declaration");
        AdvanceTo(end + 1);
        continue;
      }
      return ParseTag(e);
    }
  }

  int line() const { return line_; }

 private:
  Status Error(int line, const std::string& what) const {
    return InvalidArgumentError("line " + std::to_string(line) + ": " + what);
  }
  bool StartsWith(std::string_view p) const { return s_.substr(pos_, p.size()) == p; }
  void Advance() {
    if (s_[pos_] == '\n') ++line_;
    ++pos_;
  }
  void AdvanceTo(size_t end) {
    while (pos_ < end) Advance();
  }
  void SkipSpace() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' ||
                                s_[pos_] == '\r')) {
      Advance();
    }
  }
  static bool IsNameChar(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-' || c == ':' || c == '.';
  }
  std::string Name() {
    const size_t start = pos_;
    while (pos_ < s_.size() && IsNameChar(s_[pos_])) ++pos_;
    return std::string(s_.substr(start, pos_ - start));
  }

  StatusOr<std::string> Unescape(std::string_view raw, int line) const {
    std::string out;
    out.reserve(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '&') {
        out += raw[i];
        continue;
      }
      const size_t semi = raw.find(';', i);
      if (semi == std::string_view::npos || semi - i > 10) {
        return Error(line, "bad entity in attribute value");
      }
      const std::string_view ent = raw.substr(i + 1, semi - i - 1);
      if (ent == "amp") out += '&';
      else if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (!ent.empty() && ent[0] == '#') {
        const bool hex = ent.size() > 1 && (ent[1] == 'x' || ent[1] == 'X');
        const std::string digits(ent.substr(hex ? 2 : 1));
        char* stop = nullptr;
        const long cp = std::strtol(digits.c_str(), &stop, hex ? 16 : 10);
        if (digits.empty() || *stop != '\0' || cp <= 0 || cp > 0x10FFFF) {
          return Error(line, "bad character reference &" + std::string(ent) + ";");
        }
        // UTF-8 encode.
        if (cp < 0x80) {
          out += static_cast<char>(cp);
        } else if (cp < 0x800) {
          out += static_cast<char>(0xC0 | (cp >> 6));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
          out += static_cast<char>(0xE0 | (cp >> 12));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
          out += static_cast<char>(0xF0 | (cp >> 18));
          out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        }
      } else {
        return Error(line, "unknown entity &" + std::string(ent) + ";");
      }
      i = semi;
    }
    return out;
  }

  StatusOr<bool> ParseTag(Element* e) {
    *e = Element();
    e->line = line_;
    Advance();  // '<'
    if (pos_ < s_.size() && s_[pos_] == '/') {
      e->closing = true;
      Advance();
    }
    e->name = Name();
    if (e->name.empty()) return Error(e->line, "expected an element name after '<'");
    while (true) {
      SkipSpace();
      if (pos_ >= s_.size()) return Error(e->line, "unterminated <" + e->name + "> tag");
      const char c = s_[pos_];
      if (c == '>') {
        Advance();
        return true;
      }
      if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '>') {
        if (e->closing) return Error(line_, "malformed end tag </" + e->name + "/>");
        e->self_closing = true;
        AdvanceTo(pos_ + 2);
        return true;
      }
      if (e->closing) return Error(line_, "unexpected text in end tag </" + e->name + ">");
      const std::string key = Name();
      if (key.empty()) {
        return Error(line_, std::string("unexpected character '") + c + "' in <" + e->name + ">");
      }
      SkipSpace();
      if (pos_ >= s_.size() || s_[pos_] != '=') {
        return Error(line_, "attribute '" + key + "' of <" + e->name + "> has no value");
      }
      Advance();
      SkipSpace();
      if (pos_ >= s_.size() || (s_[pos_] != '"' && s_[pos_] != '\'')) {
        return Error(line_, "attribute '" + key + "' of <" + e->name + "> is not quoted");
      }
      const char quote = s_[pos_];
      const int value_line = line_;
      Advance();
      const size_t end = s_.find(quote, pos_);
      if (end == std::string_view::npos) {
        return Error(value_line, "unterminated value of attribute '" + key + "'");
      }
      const std::string_view raw = s_.substr(pos_, end - pos_);
      if (raw.find('<') != std::string_view::npos) {
        return Error(value_line, "'<' in the value of attribute '" + key +
                                     "' (an unterminated string?)");
      }
      AdvanceTo(end + 1);
      RL_ASSIGN_OR_RETURN(std::string value, Unescape(raw, value_line));
      e->attributes.emplace_back(key, std::move(value));
    }
  }

  std::string_view s_;
  size_t pos_ = 0;
  int line_ = 1;
};

const std::string* Attr(const Element& e, std::string_view key) {
  for (const auto& [k, v] : e.attributes) {
    if (k == key) return &v;
  }
  return nullptr;
}

Status AttrError(const Element& e, const std::string& what) {
  return InvalidArgumentError("line " + std::to_string(e.line) + ": <" + e.name + "> " + what);
}

StatusOr<int64_t> IntAttr(const Element& e, std::string_view key) {
  const std::string* v = Attr(e, key);
  if (v == nullptr) return AttrError(e, "has no '" + std::string(key) + "' attribute");
  char* stop = nullptr;
  const long long x = std::strtoll(v->c_str(), &stop, 10);
  if (v->empty() || *stop != '\0') {
    return AttrError(e, "attribute " + std::string(key) + "='" + *v + "' is not an integer");
  }
  return static_cast<int64_t>(x);
}

StatusOr<double> DoubleAttr(const Element& e, std::string_view key) {
  const std::string* v = Attr(e, key);
  if (v == nullptr) return AttrError(e, "has no '" + std::string(key) + "' attribute");
  char* stop = nullptr;
  const double x = std::strtod(v->c_str(), &stop);
  if (v->empty() || *stop != '\0') {
    return AttrError(e, "attribute " + std::string(key) + "='" + *v + "' is not a number");
  }
  return x;
}

}  // namespace

const std::string* FindTag(const OsmTags& tags, std::string_view key) {
  for (const auto& [k, v] : tags) {
    if (k == key) return &v;
  }
  return nullptr;
}

StatusOr<OsmData> ParseOsmXml(std::string_view text) {
  XmlScanner scanner(text);
  OsmData data;
  std::vector<std::string> open;  // Element stack.
  OsmTags* current_tags = nullptr;
  OsmWay* current_way = nullptr;
  OsmRelation* current_relation = nullptr;
  bool seen_root = false;
  Element e;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool more, scanner.Next(&e));
    if (!more) break;
    if (e.closing) {
      if (open.empty() || open.back() != e.name) {
        return InvalidArgumentError("line " + std::to_string(e.line) + ": end tag </" + e.name +
                                    "> does not match " +
                                    (open.empty() ? std::string("any open element")
                                                  : "<" + open.back() + ">"));
      }
      open.pop_back();
      if (e.name == "node" || e.name == "way" || e.name == "relation") {
        current_tags = nullptr;
        current_way = nullptr;
        current_relation = nullptr;
      }
      continue;
    }
    if (open.empty()) {
      if (seen_root) {
        return InvalidArgumentError("line " + std::to_string(e.line) + ": content after the root element");
      }
      if (e.name != "osm") {
        return InvalidArgumentError("line " + std::to_string(e.line) + ": root element is <" +
                                    e.name + ">, expected <osm>");
      }
      seen_root = true;
    } else if (e.name == "node") {
      OsmNode n;
      n.line = e.line;
      RL_ASSIGN_OR_RETURN(n.id, IntAttr(e, "id"));
      RL_ASSIGN_OR_RETURN(n.lat_deg, DoubleAttr(e, "lat"));
      RL_ASSIGN_OR_RETURN(n.lon_deg, DoubleAttr(e, "lon"));
      if (data.node_index.count(n.id) != 0) {
        return AttrError(e, "duplicates node id " + std::to_string(n.id));
      }
      data.node_index[n.id] = data.nodes.size();
      data.nodes.push_back(std::move(n));
      current_tags = &data.nodes.back().tags;
    } else if (e.name == "way") {
      OsmWay w;
      w.line = e.line;
      RL_ASSIGN_OR_RETURN(w.id, IntAttr(e, "id"));
      data.ways.push_back(std::move(w));
      current_way = &data.ways.back();
      current_tags = &current_way->tags;
    } else if (e.name == "relation") {
      OsmRelation r;
      r.line = e.line;
      RL_ASSIGN_OR_RETURN(r.id, IntAttr(e, "id"));
      data.relations.push_back(std::move(r));
      current_relation = &data.relations.back();
      current_tags = &current_relation->tags;
    } else if (e.name == "tag") {
      const std::string* k = Attr(e, "k");
      const std::string* v = Attr(e, "v");
      if (k == nullptr || v == nullptr) return AttrError(e, "needs both 'k' and 'v'");
      if (current_tags == nullptr) return AttrError(e, "outside a node, way or relation");
      current_tags->emplace_back(*k, *v);
    } else if (e.name == "nd") {
      if (current_way == nullptr) return AttrError(e, "outside a way");
      RL_ASSIGN_OR_RETURN(const int64_t ref, IntAttr(e, "ref"));
      current_way->node_refs.push_back(ref);
    } else if (e.name == "member") {
      if (current_relation == nullptr) return AttrError(e, "outside a relation");
      OsmRelationMember m;
      const std::string* type = Attr(e, "type");
      const std::string* role = Attr(e, "role");
      RL_ASSIGN_OR_RETURN(m.ref, IntAttr(e, "ref"));
      m.type = type != nullptr ? *type : "";
      m.role = role != nullptr ? *role : "";
      current_relation->members.push_back(std::move(m));
    }
    // Other elements (bounds, meta) are read past.
    if (!e.self_closing) open.push_back(e.name);
    if (e.self_closing && (e.name == "node" || e.name == "way" || e.name == "relation")) {
      current_tags = nullptr;
      current_way = nullptr;
      current_relation = nullptr;
    }
  }
  if (!seen_root) return InvalidArgumentError("no <osm> element: not an OSM XML document");
  if (!open.empty()) {
    return InvalidArgumentError("line " + std::to_string(scanner.line()) + ": end of file inside <" +
                                open.back() + "> (truncated file?)");
  }
  return data;
}

}  // namespace rl::mapdb
