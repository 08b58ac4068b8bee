#include "mapdb/osm_xml.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace rl::mapdb {
namespace {

Status TagError(const XmlTag& t, const std::string& what) {
  return InvalidArgumentError(t.at.ToString() + ": <" + t.name + "> " + what);
}

StatusOr<int64_t> IntAttr(const XmlTag& t, std::string_view key) {
  const std::string* v = t.Find(key);
  if (v == nullptr) return TagError(t, "has no '" + std::string(key) + "' attribute");
  char* stop = nullptr;
  errno = 0;
  const long long x = std::strtoll(v->c_str(), &stop, 10);
  if (v->empty() || *stop != '\0' || errno == ERANGE) {
    return TagError(t, "attribute " + std::string(key) + "='" + *v + "' is not a 64-bit integer");
  }
  return static_cast<int64_t>(x);
}

// As written: "nan" and "inf" parse (the importer skips the feature with the reason).
StatusOr<double> DoubleAttr(const XmlTag& t, std::string_view key) {
  const std::string* v = t.Find(key);
  if (v == nullptr) return TagError(t, "has no '" + std::string(key) + "' attribute");
  char* stop = nullptr;
  const double x = std::strtod(v->c_str(), &stop);
  if (v->empty() || *stop != '\0') {
    return TagError(t, "attribute " + std::string(key) + "='" + *v + "' is not a number");
  }
  return x;
}

// The element being read: one node, way or relation at a time (OSM does not nest them).
class OsmElementReader {
 public:
  explicit OsmElementReader(const OsmXmlHandler& handler) : handler_(handler) {}

  Status Start(const XmlTag& t, int depth) {
    if (depth == 0) {
      if (t.name != "osm") {
        return InvalidArgumentError(t.at.ToString() + ": the root element is <" + t.name +
                                    ">, expected <osm> (not an OSM XML document)");
      }
      return Status::Ok();
    }
    const bool primitive = t.name == "node" || t.name == "way" || t.name == "relation";
    if (primitive && current_ != Kind::kNone) {
      return TagError(t, "inside the element that starts at " + current_at_.ToString());
    }
    if (t.name == "node") {
      node_ = OsmNode();
      node_.line = t.at.line;
      node_.column = t.at.column;
      RL_ASSIGN_OR_RETURN(node_.id, IntAttr(t, "id"));
      RL_ASSIGN_OR_RETURN(node_.lat_deg, DoubleAttr(t, "lat"));
      RL_ASSIGN_OR_RETURN(node_.lon_deg, DoubleAttr(t, "lon"));
      Begin(Kind::kNode, t, depth, &node_.tags);
    } else if (t.name == "way") {
      way_ = OsmWay();
      way_.line = t.at.line;
      RL_ASSIGN_OR_RETURN(way_.id, IntAttr(t, "id"));
      Begin(Kind::kWay, t, depth, &way_.tags);
    } else if (t.name == "relation") {
      relation_ = OsmRelation();
      relation_.line = t.at.line;
      RL_ASSIGN_OR_RETURN(relation_.id, IntAttr(t, "id"));
      Begin(Kind::kRelation, t, depth, &relation_.tags);
    } else if (t.name == "tag") {
      const std::string* k = t.Find("k");
      const std::string* v = t.Find("v");
      if (k == nullptr || v == nullptr) return TagError(t, "needs both 'k' and 'v'");
      if (tags_ == nullptr) return TagError(t, "outside a node, way or relation");
      tags_->emplace_back(*k, *v);
    } else if (t.name == "nd") {
      if (current_ != Kind::kWay) return TagError(t, "outside a way");
      RL_ASSIGN_OR_RETURN(const int64_t ref, IntAttr(t, "ref"));
      way_.node_refs.push_back(ref);
    } else if (t.name == "member") {
      if (current_ != Kind::kRelation) return TagError(t, "outside a relation");
      OsmRelationMember m;
      RL_ASSIGN_OR_RETURN(m.ref, IntAttr(t, "ref"));
      const std::string* type = t.Find("type");
      const std::string* role = t.Find("role");
      m.type = type != nullptr ? *type : "";
      m.role = role != nullptr ? *role : "";
      relation_.members.push_back(std::move(m));
    }
    // Other elements (bounds, meta, changeset) are read past.
    if (t.self_closing && primitive) return Finish();
    return Status::Ok();
  }

  // An end tag that closes the element opened at `depth`.
  Status End(int depth) {
    if (current_ != Kind::kNone && depth == current_depth_) return Finish();
    return Status::Ok();
  }

  int64_t elements() const { return elements_; }

 private:
  enum class Kind { kNone, kNode, kWay, kRelation };

  void Begin(Kind kind, const XmlTag& t, int depth, OsmTags* tags) {
    current_ = kind;
    current_depth_ = depth;
    current_at_ = t.at;
    tags_ = tags;
  }

  Status Finish() {
    const Kind kind = current_;
    current_ = Kind::kNone;
    tags_ = nullptr;
    ++elements_;
    switch (kind) {
      case Kind::kNode: return handler_.node ? handler_.node(node_) : Status::Ok();
      case Kind::kWay: return handler_.way ? handler_.way(way_) : Status::Ok();
      case Kind::kRelation: return handler_.relation ? handler_.relation(relation_) : Status::Ok();
      case Kind::kNone: break;
    }
    return Status::Ok();
  }

  const OsmXmlHandler& handler_;
  Kind current_ = Kind::kNone;
  int current_depth_ = 0;
  XmlPosition current_at_;
  OsmTags* tags_ = nullptr;
  OsmNode node_;
  OsmWay way_;
  OsmRelation relation_;
  int64_t elements_ = 0;
};

}  // namespace

const std::string* FindTag(const OsmTags& tags, std::string_view key) {
  for (const auto& [k, v] : tags) {
    if (k == key) return &v;
  }
  return nullptr;
}

Status ReadOsmXml(const XmlInput& input, const XmlReadOptions& options, const OsmXmlHandler& handler) {
  XmlPullReader reader(input, options);
  OsmElementReader elements(handler);
  const int64_t every = static_cast<int64_t>(std::max<size_t>(1, options.chunk_bytes));
  int64_t next_progress = every;
  int depth = 0;  // Open elements.
  XmlTag t;
  while (true) {
    RL_ASSIGN_OR_RETURN(const bool more, reader.Next(&t));
    if (!more) break;
    if (t.kind == XmlTag::Kind::kEnd) {
      --depth;
      RL_RETURN_IF_ERROR(elements.End(depth));
    } else {
      RL_RETURN_IF_ERROR(elements.Start(t, depth));
      if (!t.self_closing) ++depth;
    }
    if (handler.progress && reader.bytes_read() >= next_progress) {
      next_progress = reader.bytes_read() + every;
      handler.progress(OsmXmlReadProgress{reader.bytes_read(), reader.bytes_total(),
                                          elements.elements(), false});
    }
  }
  if (handler.progress) {
    handler.progress(OsmXmlReadProgress{reader.bytes_read(), reader.bytes_total(),
                                        elements.elements(), true});
  }
  return Status::Ok();
}

}  // namespace rl::mapdb
