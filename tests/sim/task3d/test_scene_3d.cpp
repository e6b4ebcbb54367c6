#include "sim/task3d/scene_3d.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/io/episode_io_3d.h"

namespace relnav {
namespace {

std::shared_ptr<const AssetCatalog> catalog() { return shared_default_catalog(); }

void expect_same_world(const World3D& a, const World3D& b) {
  ASSERT_EQ(a.num_bodies(), b.num_bodies());
  for (int id = 1; id <= a.num_bodies(); ++id) {
    EXPECT_EQ(a.info(id).name, b.info(id).name);
    EXPECT_EQ(std::memcmp(&a.body(id).pose, &b.body(id).pose, sizeof(Pose3)), 0) << a.info(id).name;
  }
}

// Pixel rectangle [c0, c1] x [r0, r1] covering the projection of a world box;
// false when part of the box is behind the camera.
bool project_box(const Camera& cam, int w, int h, const Box3& b, float* c0, float* c1, float* r0, float* r1) {
  auto norm = [](Vec3f v) {
    const float n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    return Vec3f{v[0] / n, v[1] / n, v[2] / n};
  };
  auto cross = [](Vec3f a, Vec3f b) {
    return Vec3f{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  };
  const Vec3f f = norm(cam.forward), r = norm(cross(f, cam.up)), u = cross(r, f);
  const double th = std::tan(cam.hfov_deg * M_PI / 360), tv = th * h / w;
  *c0 = *r0 = 1e9f;
  *c1 = *r1 = -1e9f;
  for (int k = 0; k < 8; ++k) {
    const Vec3f p{k & 1 ? b.max[0] : b.min[0], k & 2 ? b.max[1] : b.min[1], k & 4 ? b.max[2] : b.min[2]};
    const Vec3f d{p[0] - cam.position[0], p[1] - cam.position[1], p[2] - cam.position[2]};
    const float z = d[0] * f[0] + d[1] * f[1] + d[2] * f[2];
    if (z < 0.01f) return false;
    const float x = (d[0] * r[0] + d[1] * r[1] + d[2] * r[2]) / z / float(th);
    const float y = (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]) / z / float(tv);
    const float col = (x + 1) / 2 * w, row = (1 - y) / 2 * h;
    *c0 = std::min(*c0, col);
    *c1 = std::max(*c1, col);
    *r0 = std::min(*r0, row);
    *r1 = std::max(*r1, row);
  }
  return true;
}

TEST(Scene3D, ScenesOverManySeedsReadAsIntended) {
  Scene3DConfig cfg;
  std::map<std::string, int> furniture_seen;
  std::set<int> relations_seen;
  int resampled = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scene3D sc = generate_scene_3d(cfg, catalog(), seed);
    const World3D& w = *sc.world;
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + sc.goal.text);
    EXPECT_EQ(verify_scene_3d(sc), "");
    EXPECT_TRUE(sc.settle.settled);
    EXPECT_GE(sc.attempts, 1);
    EXPECT_EQ(static_cast<size_t>(sc.attempts), sc.rejections.size() + 1);
    resampled += sc.attempts > 1;
    furniture_seen[sc.furniture]++;
    relations_seen.insert(static_cast<int>(sc.goal.relation));
    // Target in the goal relation, twin in the other, of the same category.
    EXPECT_EQ(w.relation(sc.target_id, sc.target_furniture_id), sc.goal.relation);
    EXPECT_EQ(w.relation(sc.twin_id, sc.twin_furniture_id), sc.twin_relation);
    EXPECT_NE(sc.twin_relation, sc.goal.relation);
    EXPECT_NE(w.relation(sc.twin_id, sc.target_furniture_id), sc.goal.relation);
    EXPECT_EQ(w.info(sc.target_id).category, w.info(sc.twin_id).category);
    EXPECT_EQ(sc.goal.target_category, w.info(sc.target_id).category_id);
    EXPECT_EQ(sc.goal.reference_category, vocabulary_3d().id(sc.furniture));
    EXPECT_EQ(sc.goal.text, goal_text_3d(w.info(sc.target_id).category, sc.goal.relation, sc.furniture));
    if (sc.furniture == "table") {
      EXPECT_TRUE(sc.goal.relation == EdgeType::kOnTop || sc.goal.relation == EdgeType::kUnder);
    } else {
      EXPECT_TRUE(sc.goal.relation == EdgeType::kOnTop || sc.goal.relation == EdgeType::kInside);
    }
    // Left copy at +y, right at -y; the target on the side it says.
    EXPECT_GT(w.body(sc.left_furniture_id).pose.position[1], 1.f);
    EXPECT_LT(w.body(sc.right_furniture_id).pose.position[1], -1.f);
    EXPECT_EQ(sc.target_furniture_id, sc.target_left ? sc.left_furniture_id : sc.right_furniture_id);
    EXPECT_EQ(sc.distractor_ids.size(), static_cast<size_t>(cfg.num_distractors));
    for (int d : sc.distractor_ids) EXPECT_NE(w.info(d).category, w.info(sc.target_id).category);
    // Every body lies in the room.
    for (const BodyInfo& b : w.infos()) {
      if (b.kind == AssetKind::kStructure) continue;
      const Box3& box = w.body(b.id).aabb;
      const Box3& room = w.spec().rooms.front().box;
      EXPECT_TRUE(is_in_room_3d(box, room)) << b.name;
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(box.min[k], room.min[k] - 0.01f) << b.name;
        EXPECT_LE(box.max[k], room.max[k] + 0.01f) << b.name;
      }
    }
  }
  EXPECT_EQ(furniture_seen.size(), 3u);
  EXPECT_EQ(relations_seen.size(), 3u);
  std::printf("[ scenes   ] furniture shelf %d cabinet %d table %d; %d of 20 resampled\n",
              furniture_seen["shelf"], furniture_seen["cabinet"], furniture_seen["table"], resampled);
}

TEST(Scene3D, SameSeedSameSceneOtherSeedOther) {
  Scene3DConfig cfg;
  const Scene3D a = generate_scene_3d(cfg, catalog(), 7), b = generate_scene_3d(cfg, catalog(), 7);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.goal.text, b.goal.text);
  EXPECT_EQ(a.target_id, b.target_id);
  expect_same_world(*a.world, *b.world);
  WorldRenderer r(cfg.width, cfg.height);
  RenderOutput oa, ob;
  r.render(*a.world, a.camera, &oa);
  r.render(*b.world, b.camera, &ob);
  EXPECT_TRUE(oa.rgb == ob.rgb);
  EXPECT_TRUE(oa.depth == ob.depth);
  EXPECT_TRUE(oa.seg == ob.seg);
  SceneGraph ga, gb;
  a.world->build_graph(a.agent, &ga);
  b.world->build_graph(b.agent, &gb);
  EXPECT_TRUE(ga == gb);
  const Scene3D c = generate_scene_3d(cfg, catalog(), 8);
  bool differs = c.goal.text != a.goal.text || c.world->num_bodies() != a.world->num_bodies();
  for (int id = 1; !differs && id <= a.world->num_bodies(); ++id)
    differs = std::memcmp(&a.world->body(id).pose, &c.world->body(id).pose, sizeof(Pose3)) != 0;
  EXPECT_TRUE(differs);
}

// The renderer skips the back faces of closed meshes, skips items outside the
// view and draws near things first (sim/render/render_gl.h). Over several
// scenes and views, that must give the image that drawing every face of every
// item in the given order gives. Frustum culling alone is also checked from
// beside the target, where the camera may stand inside a furniture copy's box
// (back-face culling then hides what is seen from inside, so that comparison is
// made from the start only).
TEST(Scene3D, CullingAndDrawOrderLeaveImagesUnchanged) {
  Scene3DConfig cfg;
  cfg.num_distractors = 8;
  GlRenderer gl(cfg.width, cfg.height);
  std::map<std::string, std::pair<int, int>> handles;  // category -> (closed, open) mesh
  int views = 0, culled_meshes = 0, items = 0, drawn_fast = 0, drawn_all = 0;
  for (uint64_t seed : {1, 2, 3, 4}) {
    const Scene3D sc = generate_scene_3d(cfg, catalog(), seed);
    std::vector<DrawItem> culled, unculled;
    for (const BodyInfo& b : sc.world->infos()) {
      auto it = handles.find(b.category);
      if (it == handles.end()) {
        Mesh mesh = catalog()->at(b.category).mesh;
        culled_meshes += mesh.closed;
        const int closed = gl.upload_mesh(mesh);
        mesh.closed = false;
        it = handles.emplace(b.category, std::make_pair(closed, gl.upload_mesh(mesh))).first;
      }
      culled.push_back({it->second.first, sc.world->body(b.id).model, static_cast<uint16_t>(b.id)});
      unculled.push_back({it->second.second, sc.world->body(b.id).model, static_cast<uint16_t>(b.id)});
    }
    std::reverse(unculled.begin(), unculled.end());  // the far walls first
    const Vec3f target = sc.world->body(sc.target_id).aabb.centre();
    for (bool near_target : {false, true})
      for (float yaw_deg : {0.f, 35.f, -60.f, 180.f}) {
        Camera cam = sc.camera;
        if (near_target)  // halfway from the start to the target, at the camera's height
          for (int k = 0; k < 2; ++k) cam.position[k] = (cam.position[k] + target[k]) / 2;
        const float a = yaw_deg * static_cast<float>(M_PI) / 180;
        cam.forward = {std::cos(a) * sc.camera.forward[0] - std::sin(a) * sc.camera.forward[1],
                       std::sin(a) * sc.camera.forward[0] + std::cos(a) * sc.camera.forward[1],
                       sc.camera.forward[2]};
        SCOPED_TRACE("seed " + std::to_string(seed) + " yaw " + std::to_string(yaw_deg) +
                     (near_target ? " near the target" : " from the start"));
        RenderOutput fast, all, plain;
        gl.set_frustum_culling(true);
        gl.render(cam, culled, &fast);
        drawn_fast += gl.last_drawn_items();
        gl.set_frustum_culling(false);
        gl.render(cam, culled, &all);
        drawn_all += gl.last_drawn_items();
        items += static_cast<int>(culled.size());
        EXPECT_TRUE(fast.rgb == all.rgb);
        EXPECT_TRUE(fast.depth == all.depth);
        EXPECT_TRUE(fast.seg == all.seg);
        ImageU16 ids;
        gl.set_frustum_culling(true);
        gl.render_ids(cam, culled, &ids);
        EXPECT_TRUE(ids == fast.seg) << "the id-only render (witness views) sees what the agent sees";
        if (!near_target) {
          gl.render(cam, unculled, &plain);
          EXPECT_TRUE(fast.rgb == plain.rgb);
          EXPECT_TRUE(fast.depth == plain.depth);
          EXPECT_TRUE(fast.seg == plain.seg);
        }
        ++views;
      }
  }
  EXPECT_EQ(views, 32);
  EXPECT_EQ(culled_meshes, static_cast<int>(handles.size())) << "every asset mesh is closed";
  EXPECT_EQ(drawn_all, items) << "without frustum culling every item is drawn";
  EXPECT_LT(drawn_fast, items * 9 / 10) << "frustum culling skipped almost nothing";
}

TEST(Scene3D, ResamplingIsDeterministic) {
  // So short a settling bound that many samples fail and are redrawn.
  Scene3DConfig cfg;
  cfg.num_distractors = 8;
  cfg.settle.max_steps = 70;
  cfg.max_attempts = 60;
  int resampled = 0;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const Scene3D a = generate_scene_3d(cfg, catalog(), seed);
    const Scene3D b = generate_scene_3d(cfg, catalog(), seed);
    EXPECT_EQ(a.attempts, b.attempts);
    EXPECT_EQ(a.rejections, b.rejections);
    expect_same_world(*a.world, *b.world);
    EXPECT_EQ(verify_scene_3d(a), "");
    resampled += a.attempts > 1;
  }
  EXPECT_GT(resampled, 0);
  // A bound nothing can meet: a one-line error after max_attempts.
  cfg.settle.max_steps = 1;
  cfg.max_attempts = 3;
  try {
    generate_scene_3d(cfg, catalog(), 1);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("3 attempts"), std::string::npos) << e.what();
  }
}

TEST(Scene3D, EachFurnitureTypeUsesItsRelationPair) {
  for (const char* f : {"shelf", "cabinet", "table"}) {
    Scene3DConfig cfg;
    cfg.furniture = f;
    std::set<int> goals;
    for (uint64_t seed = 100; seed < 106; ++seed) {
      const Scene3D sc = generate_scene_3d(cfg, catalog(), seed);
      EXPECT_EQ(sc.furniture, f);
      EXPECT_EQ(verify_scene_3d(sc), "") << f << " seed " << seed;
      goals.insert(static_cast<int>(sc.goal.relation));
      goals.insert(static_cast<int>(sc.twin_relation));
    }
    const std::set<int> want = std::string(f) == "table"
                                   ? std::set<int>{int(EdgeType::kOnTop), int(EdgeType::kUnder)}
                                   : std::set<int>{int(EdgeType::kOnTop), int(EdgeType::kInside)};
    EXPECT_EQ(goals, want) << f;
  }
}

TEST(Scene3D, SegmentationIdsAreBodiesWhoseBoxesCoverThePixel) {
  Scene3DConfig cfg;
  WorldRenderer r(cfg.width, cfg.height);
  for (uint64_t seed : {0, 1, 2}) {
    const Scene3D sc = generate_scene_3d(cfg, catalog(), seed);
    RenderOutput out;
    r.render(*sc.world, sc.camera, &out);
    std::map<int, int> pixels;
    for (int row = 0; row < out.seg.height; ++row)
      for (int col = 0; col < out.seg.width; ++col) {
        const int id = *out.seg.at(row, col);
        if (id == 0) continue;
        ASSERT_LE(id, sc.world->num_bodies());
        ++pixels[id];
        float c0, c1, r0, r1;
        if (!project_box(sc.camera, cfg.width, cfg.height, sc.world->body(id).aabb, &c0, &c1, &r0, &r1))
          continue;  // the floor, walls: partly behind the camera
        EXPECT_TRUE(col + 0.5f >= c0 - 1 && col + 0.5f <= c1 + 1 && row + 0.5f >= r0 - 1 && row + 0.5f <= r1 + 1)
            << "seed " << seed << " id " << id << " at " << row << "," << col;
      }
    // The task's bodies are all in view.
    for (int id : {sc.left_furniture_id, sc.right_furniture_id, sc.target_id, sc.twin_id})
      EXPECT_GT(pixels[id], 0) << "seed " << seed << ": " << sc.world->info(id).name << " not visible";
    EXPECT_GT(pixels[sc.world->find("floor")], 0);
  }
}

TEST(Scene3D, TargetAndTwinVisibleWithoutDistractors) {
  Scene3DConfig cfg;
  cfg.num_distractors = 0;
  WorldRenderer r(cfg.width, cfg.height);
  RenderOutput out;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Scene3D sc = generate_scene_3d(cfg, catalog(), seed);
    r.render(*sc.world, sc.camera, &out);
    int t = 0, tw = 0;
    for (uint16_t id : out.seg.data) {
      t += id == sc.target_id;
      tw += id == sc.twin_id;
    }
    EXPECT_GE(t, 3) << "seed " << seed << " " << sc.goal.text;
    EXPECT_GE(tw, 3) << "seed " << seed << " " << sc.goal.text;
  }
}

TEST(Scene3D, BothFurnitureCopiesAreWhollyInView) {
  for (const char* f : {"shelf", "cabinet", "table"}) {
    Scene3DConfig cfg;
    cfg.furniture = f;
    const Scene3D sc = generate_scene_3d(cfg, catalog(), 0);
    for (int id : {sc.left_furniture_id, sc.right_furniture_id}) {
      float c0, c1, r0, r1;
      ASSERT_TRUE(project_box(sc.camera, cfg.width, cfg.height, sc.world->body(id).aabb, &c0, &c1, &r0, &r1));
      EXPECT_GE(c0, 0.f) << f;
      EXPECT_LE(c1, float(cfg.width)) << f;
      EXPECT_GE(r0, 0.f) << f;
      EXPECT_LE(r1, float(cfg.height)) << f;
    }
  }
}

TEST(Scene3D, CameraLooksAheadPitchedDown) {
  Scene3DConfig cfg;
  const Camera c = agent_camera(AgentPose3{}, cfg);
  EXPECT_FLOAT_EQ(c.position[2], 1.2f);
  EXPECT_GT(c.forward[0], 0.8f);
  EXPECT_LT(c.forward[2], 0.f);
  EXPECT_NEAR(std::atan2(-c.forward[2], c.forward[0]) * 180 / M_PI, cfg.camera_pitch_deg, 1e-4);
  EXPECT_NEAR(c.forward[0] * c.up[0] + c.forward[2] * c.up[2], 0.f, 1e-6f);
}

TEST(Scene3D, BadConfigsAreRejected) {
  auto bad = [](auto edit) {
    Scene3DConfig c;
    edit(c);
    EXPECT_THROW(c.validate(), std::invalid_argument);
    EXPECT_THROW(generate_scene_3d(c, shared_default_catalog(), 0), std::invalid_argument);
  };
  bad([](Scene3DConfig& c) { c.furniture = "sofa"; });
  bad([](Scene3DConfig& c) { c.num_distractors = -1; });
  bad([](Scene3DConfig& c) { c.num_distractors = kMaxDistractors3D + 1; });
  bad([](Scene3DConfig& c) { c.object_categories = {"shelf"}; });
  bad([](Scene3DConfig& c) { c.hfov_deg = 200; });
  bad([](Scene3DConfig& c) { c.forward_distance = 2.9f; });
  EXPECT_NO_THROW(Scene3DConfig().validate());
}

TEST(Scene3D, StateJsonNamesEveryBody) {
  const Scene3D sc = generate_scene_3d(Scene3DConfig(), catalog(), 3);
  const nlohmann::ordered_json j = scene_3d_state_json(sc);
  ASSERT_EQ(j["bodies"].size(), static_cast<size_t>(sc.world->num_bodies()));
  for (size_t i = 0; i < j["bodies"].size(); ++i) EXPECT_EQ(j["bodies"][i]["id"], i + 1);
  EXPECT_EQ(j["target_id"], sc.target_id);
  EXPECT_EQ(j["goal"]["text"], sc.goal.text);
  EXPECT_EQ(j["quaternion_order"], "xyzw");
  EXPECT_EQ(j["bodies"][static_cast<size_t>(sc.left_furniture_id - 1)]["cavities"].size(),
            sc.world->info(sc.left_furniture_id).cavities.size());
  const ImageU8 td = render_topdown_3d(sc);
  EXPECT_EQ(td.width, 512);
  EXPECT_GT(td.height, 512);
}

TEST(Scene3D, DepthToMillimetres) {
  ImageF32 d;
  d.resize(1, 4, 1);
  d.data = {0.f, 1.2345f, 0.0001f, 100.f};
  const ImageU16 mm = depth_to_millimetres(d);
  EXPECT_EQ(mm.data, (std::vector<uint16_t>{0, 1235, 1, 65535}));
}

// The standard scene's first view against a picture committed beside this
// test: catches changes to assets, placement, physics, camera or shading that
// every other test would let through. A small mean difference is allowed for
// another Mesa build's rounding. After an intended change, regenerate with
//   RELNAV_UPDATE_GOLDEN=1 build/tests/relnav_world_tests --gtest_filter='*Golden*'
// and look at the picture before committing it.
TEST(Scene3D, StandardSceneMatchesItsGoldenImage) {
  const std::filesystem::path golden = std::filesystem::path(RELNAV_FIXTURES_DIR) / "standard_scene_seed7_rgb.png";
  Scene3DConfig cfg;  // defaults: random furniture, 4 distractors, 128 x 128
  const Scene3D sc = generate_scene_3d(cfg, catalog(), 7);
  WorldRenderer r(cfg.width, cfg.height);
  RenderOutput out;
  r.render(*sc.world, sc.camera, &out);
  const cv::Mat rgb(out.rgb.height, out.rgb.width, CV_8UC3, out.rgb.data.data());
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (std::getenv("RELNAV_UPDATE_GOLDEN")) {
    ASSERT_TRUE(cv::imwrite(golden.string(), bgr));
    GTEST_SKIP() << "wrote " << golden;
  }
  const cv::Mat want = cv::imread(golden.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(want.empty()) << "cannot read " << golden;
  ASSERT_EQ(want.size(), bgr.size());
  cv::Mat diff;
  cv::absdiff(want, bgr, diff);
  const cv::Scalar mean = cv::mean(diff);
  EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 1.0) << "mean absolute difference per channel, 0-255";
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  EXPECT_LT(cv::countNonZero(gray > 40), bgr.rows * bgr.cols / 100) << "pixels far off the golden image";
}

}  // namespace
}  // namespace relnav
