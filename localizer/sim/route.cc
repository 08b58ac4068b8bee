#include "localizer/sim/route.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "common/se2.h"
#include "localizer/sim/rng.h"

namespace rl::sim {
namespace {

struct Graph {
  std::vector<Eigen::Vector2d> vertex_m;
  std::vector<std::vector<std::pair<int, int>>> adjacent;  // (vertex, road).
};

Graph BuildUndirectedGraph(const World& world) {
  Graph g;
  std::map<std::pair<int64_t, int64_t>, int> index;  // Quantised position (cm) -> vertex.
  auto vertex_of = [&](const Eigen::Vector2d& p) {
    const auto key = std::make_pair(static_cast<int64_t>(std::llround(p.x() * 100.0)),
                                    static_cast<int64_t>(std::llround(p.y() * 100.0)));
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const int v = static_cast<int>(g.vertex_m.size());
    index.emplace(key, v);
    g.vertex_m.push_back(p);
    g.adjacent.emplace_back();
    return v;
  };
  for (size_t r = 0; r < world.roads.size(); ++r) {
    const auto& pts = world.roads[r].points_m;
    for (size_t i = 1; i < pts.size(); ++i) {
      const int a = vertex_of(pts[i - 1]), b = vertex_of(pts[i]);
      if (a == b) continue;
      g.adjacent[a].emplace_back(b, static_cast<int>(r));
      g.adjacent[b].emplace_back(a, static_cast<int>(r));
    }
  }
  return g;
}

// The disc of RouteOptions::area_radius_m; contains everything when the radius is 0.
struct Area {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double radius_m = 0.0;
  bool Contains(const Eigen::Vector2d& p_m) const { return radius_m <= 0.0 || (p_m - center_m).norm() <= radius_m; }
};

Area AreaOf(const World& world, const RouteOptions& options) {
  Area area;
  area.radius_m = options.area_radius_m;
  if (options.area_center_m) {
    area.center_m = *options.area_center_m;
    return area;
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
  for (const Road& r : world.roads) {
    for (const Eigen::Vector2d& p : r.points_m) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (lo.x() <= hi.x()) area.center_m = 0.5 * (lo + hi);
  return area;
}

std::string AreaText(const RouteOptions& options) {
  if (options.area_radius_m <= 0.0) return "";
  return " within " + std::to_string(static_cast<int>(std::lround(options.area_radius_m))) + " m of the route area's centre";
}

// Turns sharper than this are not driven (they are map seams or lanes meeting in a V).
constexpr double kMaxTurnRad = 1.75;

double TurnAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, w = c - b;
  return std::abs(WrapAngle(std::atan2(w.y(), w.x()) - std::atan2(u.y(), u.x())));
}

RoutePoint MakePoint(const World& world, const Eigen::Vector2d& p, int road, bool junction) {
  const Road& r = world.roads[road];
  RoutePoint rp;
  rp.position_m = p;
  rp.speed_limit_mps = r.speed_limit_mps;
  rp.lane_offset_m = r.two_way ? std::min(1.75, 0.25 * r.width_m) : 0.0;
  rp.road_width_m = r.width_m;
  rp.junction = junction;
  rp.lane_markings = r.lane_markings;
  rp.road = road;
  return rp;
}

StatusOr<std::vector<RoutePoint>> WalkUndirected(const World& world, const RouteOptions& options) {
  const Graph g = BuildUndirectedGraph(world);
  // States are directed edges u -> v. A state survives if it has a successor v -> w (w != u,
  // a drivable turn) that survives: pruning to a fixed point leaves exactly the states from
  // which the walk can go on for ever without a U-turn or a cusp.
  struct Edge {
    int from, to, road;
  };
  std::vector<Edge> edges;
  std::vector<std::vector<int>> out_edges(g.vertex_m.size());
  for (size_t v = 0; v < g.vertex_m.size(); ++v) {
    for (const auto& [w, road] : g.adjacent[v]) {
      out_edges[v].push_back(static_cast<int>(edges.size()));
      edges.push_back({static_cast<int>(v), w, road});
    }
  }
  auto successors = [&](int e, std::vector<int>* out) {
    out->clear();
    const Edge& E = edges[e];
    for (int f : out_edges[E.to]) {
      const Edge& F = edges[f];
      if (F.to == E.from) continue;
      if (TurnAngle(g.vertex_m[E.from], g.vertex_m[E.to], g.vertex_m[F.to]) <= kMaxTurnRad) out->push_back(f);
    }
  };
  // Outside the area: not driven (the pruning below removes what then leads nowhere).
  const Area area = AreaOf(world, options);
  std::vector<bool> alive(edges.size(), true);
  for (size_t e = 0; e < edges.size(); ++e) {
    alive[e] = area.Contains(g.vertex_m[edges[e].from]) && area.Contains(g.vertex_m[edges[e].to]);
  }
  std::vector<int> succ;
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!alive[e]) continue;
      successors(static_cast<int>(e), &succ);
      bool any = false;
      for (int f : succ) any = any || alive[f];
      if (!any) {
        alive[e] = false;
        changed = true;
      }
    }
  }
  std::vector<int> starts;
  for (size_t e = 0; e < edges.size(); ++e) {
    if (alive[e]) starts.push_back(static_cast<int>(e));
  }
  if (starts.empty()) {
    return FailedPreconditionError("world '" + world.name + "': the road network has no cycle to drive on" +
                                   AreaText(options));
  }
  Rng rng(options.seed, 0x70757465ull);
  int cur = starts[rng.UniformInt(static_cast<int>(starts.size()))];
  std::vector<RoutePoint> route;
  double length = 0.0;
  auto degree = [&](int v) { return static_cast<int>(g.adjacent[v].size()); };
  route.push_back(MakePoint(world, g.vertex_m[edges[cur].from], edges[cur].road, degree(edges[cur].from) >= 3));
  while (length < options.min_length_m) {
    const Edge& E = edges[cur];
    successors(cur, &succ);
    std::vector<int> next;
    for (int f : succ) {
      if (alive[f]) next.push_back(f);
    }
    int choice = next.front();
    if (next.size() > 1) {
      std::vector<double> w(next.size());
      double sum = 0.0;
      for (size_t k = 0; k < next.size(); ++k) {
        const double turn = TurnAngle(g.vertex_m[E.from], g.vertex_m[E.to], g.vertex_m[edges[next[k]].to]);
        w[k] = std::exp(-options.straightness * turn / M_PI);
        sum += w[k];
      }
      double u = rng.Uniform() * sum;
      for (size_t k = 0; k < next.size(); ++k) {
        u -= w[k];
        if (u <= 0.0 || k + 1 == next.size()) {
          choice = next[k];
          break;
        }
      }
    }
    route.push_back(MakePoint(world, g.vertex_m[E.to], E.road, degree(E.to) >= 3));
    length += (g.vertex_m[E.to] - g.vertex_m[E.from]).norm();
    cur = choice;
  }
  return route;
}

StatusOr<std::vector<RoutePoint>> WalkDirected(const World& world, const RouteOptions& options) {
  const int n = static_cast<int>(world.roads.size());
  if (n == 0) return FailedPreconditionError("world '" + world.name + "' has no roads");
  std::vector<std::vector<int>> successors(n);
  for (int a = 0; a < n; ++a) {
    if (world.roads[a].points_m.size() < 2) continue;
    for (int b = 0; b < n; ++b) {
      if (a == b || world.roads[b].points_m.size() < 2) continue;
      const auto& pa = world.roads[a].points_m;
      const auto& pb = world.roads[b].points_m;
      if ((pa.back() - pb.front()).norm() >= 0.5) continue;
      // A successor continues in about the same direction (no U-turn onto the opposite lane).
      const Eigen::Vector2d da = pa.back() - pa[pa.size() - 2], db = pb[1] - pb.front();
      if (da.dot(db) > 0.5 * da.norm() * db.norm()) successors[a].push_back(b);
    }
  }
  std::vector<bool> turnaround(n, false);
  // At the edge of the mapped area: turn around onto the nearest lanelet that starts close to
  // the end and runs the other way (the opposite lane).
  for (int a = 0; a < n; ++a) {
    const auto& pa = world.roads[a].points_m;
    if (!successors[a].empty() || pa.size() < 2) continue;
    const Eigen::Vector2d da = pa.back() - pa[pa.size() - 2];
    int best = -1;
    double best_d = 12.0;
    for (int b = 0; b < n; ++b) {
      const auto& pb = world.roads[b].points_m;
      if (b == a || pb.size() < 2) continue;
      const double d = (pa.back() - pb.front()).norm();
      const Eigen::Vector2d db = pb[1] - pb.front();
      // At least 5 m apart: a car cannot turn on a tighter half circle.
      if (d >= 5.0 && d < best_d && da.dot(db) < -0.5 * da.norm() * db.norm()) {
        best_d = d;
        best = b;
      }
    }
    if (best >= 0) {
      successors[a].push_back(best);
      turnaround[a] = true;
    }
  }
  // Prune lanelets that lead nowhere, so the walk does not end early; keep all when nothing
  // cyclic remains.
  const Area area = AreaOf(world, options);
  std::vector<bool> inside(n, true);
  for (int a = 0; a < n; ++a) {
    for (const Eigen::Vector2d& p : world.roads[a].points_m) inside[a] = inside[a] && area.Contains(p);
  }
  std::vector<bool> alive = inside;
  for (bool changed = true; changed;) {
    changed = false;
    for (int a = 0; a < n; ++a) {
      if (!alive[a]) continue;
      bool has = false;
      for (int b : successors[a]) has = has || alive[b];
      if (!has) {
        alive[a] = false;
        changed = true;
      }
    }
  }
  bool any = std::find(alive.begin(), alive.end(), true) != alive.end();
  if (!any && options.area_radius_m > 0.0) {
    return FailedPreconditionError("world '" + world.name + "' has no drivable cycle" + AreaText(options));
  }
  if (!any) alive.assign(n, true);
  std::vector<int> starts;
  for (int a = 0; a < n; ++a) {
    if (alive[a] && world.roads[a].points_m.size() >= 2) starts.push_back(a);
  }
  if (starts.empty()) return FailedPreconditionError("world '" + world.name + "' has no drivable lanelet");
  Rng rng(options.seed, 0x70757465ull);
  int cur = starts[rng.UniformInt(static_cast<int>(starts.size()))];
  std::vector<RoutePoint> route;
  double length = 0.0;
  while (length < options.min_length_m) {
    const auto& pts = world.roads[cur].points_m;
    std::vector<int> next;
    for (int b : successors[cur]) {
      if (alive[b]) next.push_back(b);
    }
    for (size_t i = route.empty() ? 0 : 1; i < pts.size(); ++i) {
      RoutePoint rp = MakePoint(world, pts[i], cur, i + 1 == pts.size() && next.size() > 1);
      rp.lane_offset_m = 0.0;  // A lanelet centreline is the lane centre already.
      if (!route.empty()) length += (rp.position_m - route.back().position_m).norm();
      route.push_back(rp);
    }
    if (next.empty()) break;  // End of the network: the drive stops here.
    const int prev = cur;
    cur = next[rng.UniformInt(static_cast<int>(next.size()))];
    if (turnaround[prev]) {
      // A half circle from the end of this lane to the start of the opposite one, bulging
      // forward.
      const auto& pa = world.roads[prev].points_m;
      const Eigen::Vector2d a = pa.back(), b = world.roads[cur].points_m.front();
      const Eigen::Vector2d c = 0.5 * (a + b), f = (pa.back() - pa[pa.size() - 2]).normalized();
      const double r = std::max(0.5 * (b - a).norm(), 0.5);
      const Eigen::Vector2d u = (b - a).norm() > 1e-6 ? Eigen::Vector2d((a - c) / (0.5 * (b - a).norm())) : Eigen::Vector2d(-f.y(), f.x());
      for (int k = 1; k < 12; ++k) {
        const double phi = M_PI * k / 12.0;
        RoutePoint rp = MakePoint(world, c + r * (std::cos(phi) * u + std::sin(phi) * f), prev, false);
        rp.lane_offset_m = 0.0;
        length += (rp.position_m - route.back().position_m).norm();
        route.push_back(rp);
      }
    }
  }
  return route;
}

}  // namespace

Status RouteOptions::Validate() const {
  if (!(min_length_m > 0.0 && std::isfinite(min_length_m))) return InvalidArgumentError("route length must be positive");
  if (!(area_radius_m >= 0.0 && std::isfinite(area_radius_m))) {
    return InvalidArgumentError("route area radius must be >= 0 m (0: the whole road network)");
  }
  if (area_center_m && !area_center_m->allFinite()) return InvalidArgumentError("route area centre must be finite");
  return Status::Ok();
}

StatusOr<std::vector<RoutePoint>> PlanRoute(const World& world, const RouteOptions& options) {
  RL_RETURN_IF_ERROR(options.Validate());
  if (world.roads.empty()) return FailedPreconditionError("world '" + world.name + "' has no roads");
  return world.directed_roads ? WalkDirected(world, options) : WalkUndirected(world, options);
}

}  // namespace rl::sim
