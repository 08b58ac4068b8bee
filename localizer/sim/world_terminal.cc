#include "localizer/sim/world_terminal.h"

#include <cmath>
#include <string>

#include "localizer/sim/rng.h"

namespace rl::sim {
namespace {

// A rectangular stack of containers: four walls and four corners.
void AddStack(const std::string& id, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, World* world) {
  const std::vector<Eigen::Vector2d> c = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  for (int k = 0; k < 4; ++k) {
    world->lines.push_back({id + "#w" + std::to_string(k), LandmarkClass::kWall, {c[k], c[(k + 1) % 4]}, true});
    world->points.push_back({id + "#c" + std::to_string(k), LandmarkClass::kCorner, c[k], 0.0});
  }
}

}  // namespace

Status TerminalWorldOptions::Validate() const {
  if (blocks_x < 1 || blocks_y < 1 || blocks_x > 50 || blocks_y > 50) return InvalidArgumentError("terminal: 1-50 blocks per axis");
  if (!(lane_width_m >= 12.0)) return InvalidArgumentError("terminal: lanes must be at least 12 m wide");
  if (bays_per_block < 1) return InvalidArgumentError("terminal: need at least one bay per block");
  return Status::Ok();
}

StatusOr<World> BuildTerminalWorld(const TerminalWorldOptions& o) {
  RL_RETURN_IF_ERROR(o.Validate());
  Rng rng(o.seed, 0x7465726dull);
  World world;
  world.name = "terminal";
  world.origin = {53.5060, 9.9330};  // Nominal: Hamburg harbour (Altenwerder).
  const double gap = 1.5;
  const double block_len = o.bays_per_block * o.bay_length_m + (o.bays_per_block - 1) * gap;
  const double pitch_x = block_len + o.lane_width_m, pitch_y = o.block_depth_m + o.lane_width_m;
  // Lane centrelines: vertical at x = i * pitch_x, horizontal at y = y0 + j * pitch_y.
  const double y0 = 25.0;  // The quay lane, 25 m from the quay edge at y = 0.
  const int nx = o.blocks_x + 1, ny = o.blocks_y + 1;
  auto lane_x = [&](int i) { return i * pitch_x; };
  auto lane_y = [&](int j) { return y0 + j * pitch_y; };
  for (int j = 0; j < ny; ++j) {
    Road r{"lane_h" + std::to_string(j), "terminal_lane", {}, o.lane_width_m, 8.3, true, false};
    for (int i = 0; i < nx; ++i) r.points_m.emplace_back(lane_x(i), lane_y(j));
    world.roads.push_back(r);
  }
  for (int i = 0; i < nx; ++i) {
    Road r{"lane_v" + std::to_string(i), "terminal_lane", {}, o.lane_width_m, 8.3, true, false};
    for (int j = 0; j < ny; ++j) r.points_m.emplace_back(lane_x(i), lane_y(j));
    world.roads.push_back(r);
  }
  // Quay edge along the water.
  world.lines.push_back({"quay_edge", LandmarkClass::kCurb, {{-40.0, 0.0}, {lane_x(nx - 1) + 40.0, 0.0}}, false});
  // Blocks of stacks between the lanes.
  const double half_lane = 0.5 * o.lane_width_m;
  int parked = 0;
  for (int bi = 0; bi < o.blocks_x; ++bi) {
    for (int bj = 0; bj < o.blocks_y; ++bj) {
      const double x_lo = lane_x(bi) + half_lane, y_lo = lane_y(bj) + half_lane;
      for (int k = 0; k < o.bays_per_block; ++k) {
        if (rng.Bernoulli(o.empty_bay_rate)) continue;
        const double bx = x_lo + k * (o.bay_length_m + gap);
        const std::string id = "stack_" + std::to_string(bi) + "_" + std::to_string(bj) + "_" + std::to_string(k);
        AddStack(id, {bx, y_lo}, {bx + o.bay_length_m, y_lo + o.block_depth_m}, &world);
        // Scatterers along the stack faces (twistlocks, lashing gear, container doors).
        for (double s = 1.0; s < o.bay_length_m; s += 3.0) {
          world.scatterers.push_back({{bx + s, y_lo - 0.3}, rng.Uniform(0.3, 1.0)});
          world.scatterers.push_back({{bx + s, y_lo + o.block_depth_m + 0.3}, rng.Uniform(0.3, 1.0)});
        }
      }
      // Parked containers and trailers on the block's lane side (not in the map).
      const int n_parked = rng.Poisson(o.parked_per_block);
      for (int k = 0; k < n_parked; ++k) {
        const bool container = rng.Bernoulli(0.6);
        const double len = container ? 12.2 : 13.6, wid = 2.5;
        const double x = x_lo + rng.Uniform(0.5 * len, block_len - 0.5 * len);
        const bool below = rng.Bernoulli(0.5);
        const double y = below ? y_lo - 0.4 - 0.5 * wid : y_lo + o.block_depth_m + 0.4 + 0.5 * wid;
        world.boxes.push_back({(container ? "parked_container_" : "parked_trailer_") + std::to_string(++parked),
                               container ? "parked_container" : "parked_trailer", SE2(x, y, 0.0), len, wid});
      }
    }
  }
  // Light masts: at the corners of every crossing and every ~40 m along the lanes.
  int mast = 0;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0}) {
          if (!rng.Bernoulli(0.5)) continue;
          world.points.push_back({"mast_" + std::to_string(++mast), LandmarkClass::kPole,
                                  {lane_x(i) + sx * (half_lane + 1.5), lane_y(j) + sy * (half_lane + 1.5)}, 0.3});
        }
      }
    }
  }
  // Along the quay lane, on the quay side (inland lanes have parked boxes along their sides).
  for (double x = 20.0; x < lane_x(nx - 1); x += 40.0) {
    world.points.push_back({"mast_" + std::to_string(++mast), LandmarkClass::kPole, {x, lane_y(0) - half_lane + 0.8}, 0.3});
  }
  return world;
}

}  // namespace rl::sim
