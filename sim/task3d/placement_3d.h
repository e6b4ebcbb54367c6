// Setting objects down in a 3D scene before physics: the flat places
// furniture offers (slots) and a placer that drops objects on them without
// overlaps. Shared by the directed and the exploratory scene generators; the
// draws come from the caller's Rng, in a fixed order, so a scene stays a
// function of its seed.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "graph/scene_graph.h"
#include "sim/asset/asset_catalog.h"
#include "sim/base/rng.h"
#include "sim/physics/world_spec.h"

namespace relnav {

// A flat place an object can be set down on.
struct Slot {
  int furniture = -1;                    // the caller's index of the piece; -1 = the floor
  EdgeType relation = EdgeType::kOnTop;  // what an object set here should read as
  Box3 surface;                          // flat box at the support's height (world)
  float headroom = 0;                    // free height above the surface
};

// The slots of furniture asset `fa` standing at `position` turned
// `quarter_turns` about +z, appended to `slots`: its top (on_top, 0.5 m of
// headroom), its boards under a cavity (inside, the cavity's height) and the
// floor of each under-space (under, up to the underside of the top).
void add_furniture_slots(const Asset& fa, const Vec3f& position, int quarter_turns, int furniture,
                         std::vector<Slot>* slots);

struct PlacementOptions {
  float drop_height = 0.01f;  // objects start this far above their support
  float edge_margin = 0.02f;  // footprints keep this far inside a support's edges
  float object_gap = 0.02f;   // objects start at least this far apart (AABBs)
  int max_tries = 200;        // per object
};

// Whether a floor spot is refused: the object's start box and its footprint
// centre (x, y) and extent.
using FloorCheck = std::function<bool(const Box3& box, float cx, float cy, const Vec3f& extent)>;

class ObjectPlacer {
 public:
  ObjectPlacer(const AssetCatalog& catalog, const PlacementOptions& options, Rng* rng)
      : cat_(catalog), opt_(options), rng_(*rng) {}

  // Sets `category` down at a random pose (slot, yaw, place on it, in that
  // order of draws) on one of `choices`, appending its body to `spec`; false
  // when no free spot turned up within max_tries. Floor slots ask
  // `floor_blocked` too.
  bool place(const std::string& category, const std::string& name, const std::vector<const Slot*>& choices,
             const FloorCheck& floor_blocked, WorldSpec* spec);

 private:
  const AssetCatalog& cat_;
  PlacementOptions opt_;
  Rng& rng_;
  std::vector<Box3> placed_;  // start boxes so far
};

// Whether two boxes come within `gap` of each other on every axis.
bool boxes_overlap(const Box3& a, const Box3& b, float gap);

}  // namespace relnav
