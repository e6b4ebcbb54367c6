// The files `relnav scene3d` writes for one 3D scene (formats in docs/file-formats.md, "Scene folders").
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/base/file_io.h"
#include "sim/render/render_gl.h"
#include "sim/task3d/env_3d.h"
#include "sim/task3d/scene_3d.h"

namespace relnav {

// The exploratory task's home around a scene: its plan, and the rooms of the
// start and the target. No layout for the directed task.
struct HomeView {
  const HomeLayout* layout = nullptr;
  int start_room = -1, target_room = -1;
};
// The home of env's episode; no layout where the env plays the directed task.
HomeView home_view(const Env3D& env);

// state.json: camera, every body (pose, AABB, furniture regions), goal,
// target / twin ids, seed and attempts; with a home, its rooms (type and
// bounds), doorways, start_room and target_room, and the goal's room.
// Quaternions are [x, y, z, w].
nlohmann::ordered_json scene_3d_state_json(const Scene3D& scene, const HomeView& home = {});

// Depth in metres -> 16-bit millimetres (rounded, clamped to 65535); 0 stays 0 (nothing).
ImageU16 depth_to_millimetres(const ImageF32& depth);
// PNG bytes of a 16-bit single-channel image. Throws std::runtime_error.
std::vector<uint8_t> encode_png_u16(const ImageU16& img);

// A top-down map (RGB): room, furniture footprints with names, objects coloured
// by their material, the target (green ring) and twin (red ring), the agent with
// its heading and field of view, and a legend. World +x points up the image,
// +y to the left, as the agent sees it. `path` (x-y of each point; z ignored),
// when given, is drawn as a polyline under the agent: where it has been. With
// a home: each room with its type's name (the start's and the target's
// marked), its walls and doorways, instead of the one room.
ImageU8 render_topdown_3d(const Scene3D& scene, int size = 512, const std::vector<Vec3f>& path = {},
                          const HomeView& home = {});

// Writes DIR/<seed>/{rgb.png, depth.png, seg.png, graph.json, graph.png,
// topdown.png, state.json}, all or nothing. `view` is the agent camera's
// render of the scene, `graph` its scene graph.
void write_scene_3d(const Scene3D& scene, const RenderOutput& view, const SceneGraph& graph,
                    const std::filesystem::path& dir, Sync sync = Sync::kNow, const HomeView& home = {});

}  // namespace relnav
