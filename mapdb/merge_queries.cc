// The fleet merge's queries against the map (mapdb/MERGE.md, "Moved landmarks from candidates
// (move)", "Candidates of unknown class (radar)"): landmarks near a point, the landmark a
// candidate cluster may be a move of, and the class the map around a point suggests.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "mapdb/landmark_proto.h"
#include "mapdb/merge_internal.h"
#include "mapdb/review_rows.h"
#include "mapdb/sqlite_db.h"

namespace rl::mapdb::merge_internal {

using sqlite::Statement;

StatusOr<std::optional<Landmark>> Merger::MissedLandmarkNear(LandmarkClass cls, const LatLon& p,
                                                             const std::set<std::string>& cluster_drives) {
  const double r = o_.moved_search_radius_m;
  if (!(r > 0.0)) return std::optional<Landmark>();
  const LocalEnFrame frame(p);
  RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r));
  std::optional<Landmark> best;
  double best_m = r;
  for (const Landmark& l : list.landmarks) {
    if (l.geometry_wgs84.size() != 1 || l.state != LandmarkState::kActive || moved_this_pass_.count(l.id.value())) {
      continue;
    }
    const double d = frame.ToEn(l.geometry_wgs84[0]).norm();
    if (d > best_m) continue;
    RL_ASSIGN_OR_RETURN(const auto pending_geom, PendingFor(l.id.value(), false));
    if (pending_geom.first != 0) continue;
    RL_ASSIGN_OR_RETURN(const double last_positive, LastPositive(l));
    RL_ASSIGN_OR_RETURN(Statement * s, c_->Prepare(
        "SELECT count(DISTINCT b.drive_id) FROM fleet_negative n JOIN observation_batches b "
        "ON b.rowid = n.batch_seq WHERE n.landmark_id = ?1 AND n.last_checked_unix_s > ?2"));
    s->Bind(1, l.id.value()).Bind(2, last_positive);
    RL_ASSIGN_OR_RETURN(const bool row, s->Step());
    const int64_t drives = row ? s->Int(0) : 0;
    s->Reset();
    if (drives < o_.min_moved_negative_drives) {
      // Or: none of the drives that saw the cluster associated it (a landmark moved by about
      // a metre is "seen" through the detections at its new place, so it gets no misses).
      // Not for corners: building outlines have vertices closer than the search radius, and a
      // missing vertex next to an unassociated one is no move.
      if (cls == LandmarkClass::kCorner) continue;
      RL_ASSIGN_OR_RETURN(Statement * a, c_->Prepare(
          "SELECT DISTINCT b.drive_id FROM fleet_observations o JOIN observation_batches b "
          "ON b.rowid = o.batch_seq WHERE o.landmark_id = ?1"));
      a->Bind(1, l.id.value());
      bool associated = false;
      while (true) {
        RL_ASSIGN_OR_RETURN(const bool r, a->Step());
        if (!r) break;
        associated = associated || cluster_drives.count(std::string(a->Text(0))) > 0;
      }
      a->Reset();
      if (associated) continue;
    }
    best = l;
    best_m = d;
  }
  return best;
}

StatusOr<PointClassInference> Merger::InferClassAt(const LatLon& p) {
  const LocalEnFrame frame(p);
  PointClassContext context;
  RL_ASSIGN_OR_RETURN(const LandmarkList walls,
                      QueryAround(LandmarkClass::kWall, frame, o_.corner_vertex_radius_m + 0.5));
  for (const Landmark& w : walls.landmarks) {
    if (w.state != LandmarkState::kActive) continue;
    for (const LatLon& v : w.geometry_wgs84) context.wall_vertices_en_m.push_back(frame.ToEn(v));
  }
  for (LandmarkClass cls : {LandmarkClass::kPole, LandmarkClass::kTree}) {
    RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, o_.class_context_radius_m));
    for (const Landmark& l : list.landmarks) {
      if (l.state != LandmarkState::kActive || l.geometry_wgs84.size() != 1) continue;
      context.points_en_m.push_back({cls, frame.ToEn(l.geometry_wgs84[0])});
    }
  }
  return InferPointClassFromMap(Eigen::Vector2d::Zero(), context, o_.corner_vertex_radius_m,
                                o_.class_context_radius_m);
}

StatusOr<std::optional<Landmark>> Merger::NearestActivePointOfAnyClass(const LatLon& p, double r_m) {
  std::optional<Landmark> best;
  double best_m = r_m;
  const LocalEnFrame frame(p);
  for (LandmarkClass cls : {LandmarkClass::kPole, LandmarkClass::kTree, LandmarkClass::kCorner}) {
    RL_ASSIGN_OR_RETURN(const std::optional<Landmark> l, NearestActivePoint(cls, p, r_m));
    if (!l) continue;
    const double d = frame.ToEn(l->geometry_wgs84[0]).norm();
    if (d <= best_m) {
      best = l;
      best_m = d;
    }
  }
  return best;
}

StatusOr<LandmarkList> Merger::QueryAround(LandmarkClass cls, const LocalEnFrame& frame, double r_m) {
  const LatLon lo = frame.ToLatLon(Eigen::Vector2d(-r_m, -r_m));
  const LatLon hi = frame.ToLatLon(Eigen::Vector2d(r_m, r_m));
  LandmarkQuery q;
  q.bbox = GeoBox{lo.lon_deg, lo.lat_deg, hi.lon_deg, hi.lat_deg};
  q.classes = {cls};
  q.max_results = 64;
  return map_.QueryLandmarks(q);
}

StatusOr<std::optional<Landmark>> Merger::NearestActivePoint(LandmarkClass cls, const LatLon& p, double r_m) {
  const LocalEnFrame frame(p);
  RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r_m));
  std::optional<Landmark> best;
  double best_m = r_m;
  for (const Landmark& l : list.landmarks) {
    if (l.geometry_wgs84.size() != 1 || l.state != LandmarkState::kActive) continue;
    const double d = frame.ToEn(l.geometry_wgs84[0]).norm();
    if (d <= best_m) {
      best = l;
      best_m = d;
    }
  }
  return best;
}

StatusOr<bool> Merger::NearActiveLandmark(LandmarkClass cls, const LatLon& p, const LocalEnFrame& frame) {
  const double r = o_.existing_landmark_radius_m;
  RL_ASSIGN_OR_RETURN(const LandmarkList list, QueryAround(cls, frame, r));
  const Eigen::Vector2d origin = frame.ToEn(p);
  for (const Landmark& l : list.landmarks) {
    if (l.geometry_wgs84.size() == 1) {
      if ((frame.ToEn(l.geometry_wgs84[0]) - origin).norm() <= r) return true;
      continue;
    }
    for (size_t i = 0; i + 1 < l.geometry_wgs84.size(); ++i) {
      if (PointSegmentDistance(origin, frame.ToEn(l.geometry_wgs84[i]),
                               frame.ToEn(l.geometry_wgs84[i + 1])) <= r) {
        return true;
      }
    }
  }
  return false;
}

}  // namespace rl::mapdb::merge_internal
