#include "sim/home/home_layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "sim/asset/vocabulary_3d.h"
#include "sim/nav/nav_grid.h"

namespace relnav {
namespace {

bool same_rect(const Rect2& a, const Rect2& b) { return a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1; }

bool same_layout(const HomeLayout& a, const HomeLayout& b) {
  if (a.rooms.size() != b.rooms.size() || a.doors.size() != b.doors.size() || a.walls.size() != b.walls.size())
    return false;
  for (size_t i = 0; i < a.rooms.size(); ++i)
    if (a.rooms[i].type != b.rooms[i].type || !same_rect(a.rooms[i].interior, b.rooms[i].interior)) return false;
  for (size_t i = 0; i < a.doors.size(); ++i)
    if (a.doors[i].room_a != b.doors[i].room_a || !same_rect(a.doors[i].opening, b.doors[i].opening)) return false;
  for (size_t i = 0; i < a.walls.size(); ++i)
    if (!same_rect(a.walls[i], b.walls[i])) return false;
  return same_rect(a.bounds, b.bounds);
}

std::array<float, 2> centre(const Rect2& r) { return {0.5f * (r.x0 + r.x1), 0.5f * (r.y0 + r.y1)}; }

TEST(HomeLayout, TheSameSeedGivesTheSameHomeAndOthersDiffer) {
  const HomeLayoutConfig cfg;
  EXPECT_TRUE(same_layout(generate_home_layout(cfg, 7), generate_home_layout(cfg, 7)));
  int differ = 0;
  for (uint64_t s = 0; s < 20; ++s) differ += !same_layout(generate_home_layout(cfg, s), generate_home_layout(cfg, s + 1));
  EXPECT_EQ(differ, 20);
}

// Every home keeps the rules, whatever the room count: rooms apart and typed,
// doorways between neighbours, every room reachable.
TEST(HomeLayout, HomesKeepTheRulesOverManySeedsAndRoomCounts) {
  std::set<int> counts;
  std::set<RoomType> types;
  for (const auto& [lo, hi] : {std::pair{3, 9}, std::pair{4, 6}, std::pair{2, 2}, std::pair{12, 12}}) {
    HomeLayoutConfig cfg;
    cfg.min_rooms = lo, cfg.max_rooms = hi;
    for (uint64_t seed = 0; seed < 150; ++seed) {
      const HomeLayout home = generate_home_layout(cfg, seed);
      const int n = static_cast<int>(home.rooms.size());
      ASSERT_GE(n, lo);
      ASSERT_LE(n, hi);
      counts.insert(n);
      ASSERT_EQ(verify_home_layout(home, 0.2f), "") << "seed " << seed << ", " << n << " rooms";
      EXPECT_GE(static_cast<int>(home.doors.size()), n - 1);
      std::set<RoomType> here;
      for (const RoomPlan& r : home.rooms) {
        here.insert(r.type);
        const float w = r.interior.x1 - r.interior.x0, d = r.interior.y1 - r.interior.y0;
        EXPECT_GE(w, cfg.min_room_side - 1e-4f);
        EXPECT_LE(d, cfg.max_room_side + 1e-4f);
        EXPECT_EQ(home.room_at(centre(r.interior)[0], centre(r.interior)[1]), &r - home.rooms.data());
      }
      // The first rooms of a home are of different types.
      EXPECT_EQ(static_cast<int>(here.size()), std::min(n, kNumRoomTypes)) << "seed " << seed;
      types.insert(here.begin(), here.end());
    }
  }
  EXPECT_EQ(counts, (std::set<int>{2, 3, 4, 5, 6, 7, 8, 9, 12}));
  EXPECT_EQ(static_cast<int>(types.size()), kNumRoomTypes);
}

// What the agent's disc can walk: from the middle of the first room, the
// middle of every room, through the doorways (the grid grows walls by the
// agent's radius).
TEST(HomeLayout, TheAgentsDiscReachesEveryRoomThroughTheDoorways) {
  HomeLayoutConfig cfg;
  cfg.min_rooms = 3, cfg.max_rooms = 9;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const HomeLayout home = generate_home_layout(cfg, seed);
    const NavGrid grid(home.bounds, home.walls, {0.05f, 0.2f});
    const auto c0 = centre(home.rooms[0].interior);
    const std::vector<float> reach = grid.reachable_from(c0[0], c0[1]);
    for (const RoomPlan& r : home.rooms) {
      const auto c = centre(r.interior);
      EXPECT_TRUE(std::isfinite(grid.distance_at(reach, c[0], c[1]))) << "seed " << seed << ", room " << &r - home.rooms.data();
    }
    // ...and with the doorways walled up, no room reaches another.
    std::vector<Rect2> closed = home.walls;
    for (const Doorway& d : home.doors) closed.push_back(d.opening);
    const NavGrid shut(home.bounds, closed, {0.05f, 0.2f});
    const std::vector<float> alone = shut.reachable_from(c0[0], c0[1]);
    for (size_t r = 1; r < home.rooms.size(); ++r) {
      const auto c = centre(home.rooms[r].interior);
      EXPECT_FALSE(std::isfinite(shut.distance_at(alone, c[0], c[1]))) << "seed " << seed << ", room " << r;
    }
  }
}

TEST(HomeLayout, DoorsBetweenCountsTheFewestDoorways) {
  const HomeLayout home = generate_home_layout({}, 3);
  const auto next = home.neighbours();
  for (size_t a = 0; a < home.rooms.size(); ++a) {
    EXPECT_EQ(home.doors_between(a, a), 0);
    for (int b : next[a]) EXPECT_EQ(home.doors_between(a, b), 1);
  }
}

TEST(HomeLayout, BadSettingsAreOneLineErrorsNamingTheField) {
  auto refused = [](auto change, const std::string& words) {
    HomeLayoutConfig cfg;
    change(cfg);
    try {
      cfg.validate();
      ADD_FAILURE() << "accepted: " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  };
  refused([](HomeLayoutConfig& c) { c.min_rooms = 5, c.max_rooms = 4; }, "rooms must be a range within 2..12, not 5:4");
  refused([](HomeLayoutConfig& c) { c.min_rooms = 1; }, "rooms must be a range");
  refused([](HomeLayoutConfig& c) { c.max_rooms = 13; }, "rooms must be a range");
  refused([](HomeLayoutConfig& c) { c.min_room_side = 1.0f; }, "room sides");
  refused([](HomeLayoutConfig& c) { c.door_width = 0; }, "door_width");
  refused([](HomeLayoutConfig& c) { c.extra_door_prob = 2; }, "extra_door_prob");
  refused([](HomeLayoutConfig& c) { c.wall_height = NAN; }, "wall_height");
  EXPECT_THROW(generate_home_layout([] {
                 HomeLayoutConfig c;
                 c.max_rooms = 0;
                 return c;
               }(), 1),
               std::invalid_argument);
}

TEST(HomeLayout, RoomTypeNamesReadBack) {
  for (int t = 0; t < kNumRoomTypes; ++t) {
    RoomType back;
    ASSERT_TRUE(room_type_from_name(room_type_name(static_cast<RoomType>(t)), &back));
    EXPECT_EQ(static_cast<int>(back), t);
  }
  RoomType none;
  EXPECT_FALSE(room_type_from_name("garage", &none));
}

// Room nodes carry their type as a category of the 3D vocabulary.
TEST(HomeLayout, EveryRoomTypeIsACategoryOfTheHomeVocabulary) {
  for (int t = 0; t < kNumRoomTypes; ++t) EXPECT_GE(vocabulary_home().id(room_type_name(static_cast<RoomType>(t))), 0);
  EXPECT_EQ(std::vector<std::string>(vocabulary_home().categories.begin(),
                                     vocabulary_home().categories.begin() + vocabulary_3d().size()),
            vocabulary_3d().categories);
}

}  // namespace
}  // namespace relnav
