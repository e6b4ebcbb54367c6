#include "sim/task/task_config.h"

#include <gtest/gtest.h>

#include <string>

namespace relnav {
namespace {

void set(TaskConfig* c, const std::string& key, const std::string& value) { set_task_config_value(c, key, value); }

TEST(TaskConfig, DistractorRangesAreParsedWholeAndBounded) {
  int lo, hi;
  EXPECT_THROW(parse_distractor_range("5:2", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range("-1:2", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range("a:b", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range("0:9999", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range("", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range(" 5", &lo, &hi), std::invalid_argument);
  EXPECT_THROW(parse_distractor_range("1:+5", &lo, &hi), std::invalid_argument);
  parse_distractor_range("0:75", &lo, &hi);
  EXPECT_EQ(lo, 0);
  EXPECT_EQ(hi, 75);
  parse_distractor_range("8", &lo, &hi);
  EXPECT_EQ(lo, 8);
  EXPECT_EQ(hi, 8);
}

TEST(TaskConfig, EvaluationCopyTurnsTrainingAidsOffAndNothingElse) {
  TaskConfig c;
  set(&c, "task", "3d");
  set(&c, "curriculum_start_prob", "0.5");
  set(&c, "episodes_per_scene", "4");
  set(&c, "shaping_scale", "2");
  set(&c, "curriculum_far_prob", "0.25");
  set(&c, "room_reward", "0.5");
  const TaskConfig e = c.for_evaluation();
  EXPECT_EQ(e.nav3d.curriculum_start_prob, 0.f);
  EXPECT_EQ(e.nav3d.curriculum_far_prob, 0.f);
  EXPECT_EQ(c.nav3d.curriculum_far_prob, 0.25f);
  EXPECT_EQ(e.nav3d.room_reward, 0.5f);  // a reward, not a start: rewards change no SR or SPL
  EXPECT_EQ(c.nav3d.curriculum_start_prob, 0.5f);
  EXPECT_EQ(e.nav3d.episodes_per_scene, 1);
  EXPECT_EQ(c.env_3d().episodes_per_scene, 4);
  EXPECT_EQ(c.spec().episodes_per_scene, 4);
  EXPECT_EQ(e.nav3d.shaping_scale, 2.f);
  EXPECT_EQ(e.kind, TaskKind::k3D);
}

TEST(TaskConfig, CapabilitiesAgreeWithTheSpec) {
  for (const char* task : {"2d", "3d", "explore"}) {
    TaskConfig c;
    set(&c, "task", task);
    if (c.has_navigation()) set(&c, "distractors", "2");
    const EnvSpec spec = c.spec();
    EXPECT_EQ(c.has_navigation(), spec.has_navigation) << task;
    EXPECT_EQ(c.has_depth(), spec.has_depth) << task;
    EXPECT_EQ(spec.task, task);
  }
}

TEST(TaskConfig, SharedKeysReachEitherTasksEnvFromOnePlace) {
  TaskConfig c;
  set(&c, "distractors", "3");
  set(&c, "width", "64");
  set(&c, "height", "48");
  set(&c, "dummy_types", "2");
  EXPECT_EQ(c.env_2d().width, 64);
  EXPECT_EQ(c.env_2d().min_distractors, 3);
  EXPECT_EQ(c.env_2d().dummy_types.size(), 2u);
  set(&c, "task", "3d");
  set(&c, "furniture", "table");
  EXPECT_EQ(c.env_3d().scene.width, 64);
  EXPECT_EQ(c.env_3d().scene.height, 48);
  EXPECT_EQ(c.env_3d().scene.num_distractors, 3);
  EXPECT_EQ(c.env_3d().scene.furniture, "table");
  c.validate();
  EXPECT_EQ(c.spec().task, "3d");
  EXPECT_EQ(c.make_env()->spec().width, 64);
  EXPECT_EQ(task_name(c.kind), std::string("3d"));
}

TEST(TaskConfig, BadTaskNamesAndRangesAreRefusedByKey) {
  TaskConfig c;
  try {
    set(&c, "task", "4d");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "config key 'task': unknown task '4d' (known: 2d, 3d, explore)");
  }
  EXPECT_THROW(set(&c, "distractors", "9:1"), std::invalid_argument);
  EXPECT_THROW(set(&c, "dummy_types", "sofa"), std::invalid_argument);
  EXPECT_EQ(c.distractors, "0:0");  // a refused value leaves the config as it was
  set(&c, "task", "3d");
  set(&c, "distractors", "2:6");
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(TaskConfig, ExploreTakesItsRoomsDistractorsAndStepLimitFromTheSharedKeys) {
  TaskConfig c;
  set(&c, "task", "explore");
  EXPECT_EQ(c.episode_step_limit(), 500);  // the task's own default
  set(&c, "rooms", "3:7");
  set(&c, "distractors", "12");
  set(&c, "width", "64");
  c.validate();
  const Env3DConfig e = c.env_3d();
  EXPECT_TRUE(e.explore);
  EXPECT_EQ(e.home.layout.min_rooms, 3);
  EXPECT_EQ(e.home.layout.max_rooms, 7);
  EXPECT_EQ(e.home.num_distractors, 12);
  EXPECT_EQ(e.max_episode_steps, 500);
  EXPECT_EQ(e.scene.width, 64);
  const EnvSpec spec = c.spec();
  EXPECT_EQ(spec.task, "explore");
  EXPECT_TRUE(spec.goal_has_room);
  EXPECT_EQ(spec.max_episode_steps, 500);
  set(&c, "max_episode_steps", "80");
  EXPECT_EQ(c.env_3d().max_episode_steps, 80);
  set(&c, "rooms", "5");
  EXPECT_EQ(c.env_3d().home.layout.min_rooms, 5);
  EXPECT_EQ(c.env_3d().home.layout.max_rooms, 5);

  // The directed task keeps its own limit and ignores the rooms.
  TaskConfig d;
  set(&d, "task", "3d");
  EXPECT_EQ(d.env_3d().max_episode_steps, 100);
  EXPECT_FALSE(d.env_3d().explore);
  EXPECT_FALSE(d.spec().goal_has_room);
}

TEST(TaskConfig, BadRoomRangesAndStepLimitsAreOneLineErrorsNamingTheKey) {
  TaskConfig c;
  set(&c, "task", "explore");
  for (const char* bad : {"1", "13", "6:3", "2:20", "a", "", "3:", " 4"}) {
    try {
      set(&c, "rooms", bad);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("config key 'rooms': '" + std::string(bad) + "'", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  EXPECT_EQ(c.env_3d().home.layout.min_rooms, 4);  // a refused value leaves the config as it was
  EXPECT_THROW(set(&c, "max_episode_steps", "0"), std::invalid_argument);
  set(&c, "distractors", "2:6");
  EXPECT_THROW(c.validate(), std::invalid_argument);
  set(&c, "distractors", "61");  // more than a home takes
  EXPECT_THROW(c.validate(), std::invalid_argument);
  set(&c, "distractors", "8");
  c.validate();
  set(&c, "furniture", "shelf");  // a home furnishes each room by its type
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(TaskConfig, UnknownKeysAreNamedWithTheKnownOnes) {
  TaskConfig c;
  try {
    set(&c, "lr", "0.1");  // a training key, not a task key
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("unknown config key 'lr' (known: task, distractors, dummy_types, width", 0), 0u)
        << e.what();
  }
}

TEST(TaskConfig, EachTaskReadsItsOwnKeys) {
  EXPECT_TRUE(task_key_applies(TaskKind::k2D, "width"));
  EXPECT_TRUE(task_key_applies(TaskKind::k2D, "dummy_types"));
  EXPECT_FALSE(task_key_applies(TaskKind::k2D, "room_reward"));
  EXPECT_FALSE(task_key_applies(TaskKind::k2D, "max_episode_steps"));
  EXPECT_TRUE(task_key_applies(TaskKind::k2D, "lr"));  // not a task key
  EXPECT_TRUE(task_key_applies(TaskKind::k3D, "room_reward"));
  EXPECT_FALSE(task_key_applies(TaskKind::k3D, "rooms"));
  EXPECT_FALSE(task_key_applies(TaskKind::k3D, "dummy_types"));
  EXPECT_TRUE(task_key_applies(TaskKind::kExplore, "rooms"));
  EXPECT_FALSE(task_key_applies(TaskKind::kExplore, "dummy_types"));
}

TEST(TaskConfig, FloatKeysAreWrittenAsTypedAndReadBackToTheSameFloat) {
  const auto& keys = task_config_keys();
  auto key = [&](const std::string& name) -> const ConfigKey<TaskConfig>& {
    for (const auto& k : keys)
      if (name == k.key) return k;
    throw std::logic_error("no key " + name);
  };
  TaskConfig c;
  set(&c, "task", "3d");
  EXPECT_EQ(key("time_penalty").get(c).dump(), "0.01");  // the default 0.01f
  for (const std::string text : {"0.1", "0.3", "1e-07", "3.4028235e+38", "1.17549435e-38", "1.4e-45"}) {
    set(&c, "time_penalty", text);
    const float f = c.nav3d.time_penalty;
    const std::string written = key("time_penalty").get(c).dump();
    TaskConfig back;
    set(&back, "task", "3d");
    set(&back, "time_penalty", written);
    EXPECT_EQ(back.nav3d.time_penalty, f) << text << " written as " << written;
  }
  set(&c, "time_penalty", "0.3");
  EXPECT_EQ(key("time_penalty").get(c).dump(), "0.3");
  EXPECT_EQ(float_json(1.4e-45f).dump(), "1e-45");  // the smallest denormal, shortest text
}

}  // namespace
}  // namespace relnav
