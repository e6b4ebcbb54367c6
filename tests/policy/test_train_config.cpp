#include "policy/train_config.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace relnav {
namespace {

using nlohmann::json;

TEST(TrainConfigDefaults, TheTwoDTaskStartsFromTrainConfigAsBefore) {
  TrainConfig plain;
  plain.model = "sg_td";
  EXPECT_EQ(config_to_json(config_from_json({{"model", "sg_td"}})), config_to_json(plain));
  EXPECT_EQ(config_to_json(config_from_json({{"task", "2d"}, {"model", "sg_td"}})), config_to_json(plain));
}

TEST(TrainConfigDefaults, TheThreeDTaskStartsFromTheFastRecipe) {
  const TrainConfig c = config_from_json({{"task", "3d"}, {"model", "rgbd_sg_td"}});
  c.validate();
  EXPECT_TRUE(c.task.has_navigation());
  EXPECT_EQ(c.task.width, 64);
  EXPECT_EQ(c.task.height, 64);
  EXPECT_EQ(c.task.distractors, "4");
  EXPECT_EQ(c.task.episode_step_limit(), 60);
  EXPECT_EQ(c.shards, 2);
  EXPECT_EQ(c.net.resnet.widths, (std::vector<int>{16, 32, 64}));
  EXPECT_NE(config_to_json(c), config_to_json(default_config_for(TaskConfig{})));
  // The same recipe however the task is named.
  TaskConfig t;
  set_task_config_value(&t, "task", "3d");
  TrainConfig d = default_config_for(t);
  d.model = "rgbd_sg_td";
  EXPECT_EQ(config_to_json(d), config_to_json(c));
}

TEST(TrainConfigKeys, RgbdEncoderIsSeparateOrFused) {
  // The 3D defaults fuse; the 2D task's (TrainConfig{}) keep separate encoders.
  EXPECT_EQ(config_from_json({{"model", "rgb_sg_td"}}).net.rgbd_encoder, "separate");
  TrainConfig c = config_from_json({{"task", "3d"}, {"model", "rgbd_sg_td"}});
  EXPECT_EQ(c.net.rgbd_encoder, "fused");
  apply_override(&c, "rgbd_encoder=separate");
  c.validate();
  EXPECT_EQ(config_to_json(c).at("rgbd_encoder"), "separate");
  const auto message = [](TrainConfig t) {
    try {
      t.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // A model without depth takes the key (the 3D defaults give it to every model).
  c.model = "sg_td";
  EXPECT_EQ(message(c), "accepted");
  c.model = "rgbd";
  c.net.rgbd_encoder = "both";
  EXPECT_NE(message(c).find("unknown value 'both'"), std::string::npos) << message(c);
  // A checkpoint's config.json from before the key reads as separate.
  json old = config_to_json(config_from_json({{"task", "3d"}, {"model", "rgbd"}, {"rgbd_encoder", "fused"}}));
  old.erase("rgbd_encoder");
  TrainConfig resumed;
  apply_json(&resumed, old);
  EXPECT_EQ(resumed.net.rgbd_encoder, "separate");
}

TEST(TrainConfigDefaults, KeysGivenWinOverTheTasksDefaultsInAnyOrder) {
  const TrainConfig c =
      config_from_json({{"num_envs", 8}, {"width", 32}, {"height", 32}, {"task", "3d"}, {"update_epochs", 3}});
  EXPECT_EQ(c.num_envs, 8);
  EXPECT_EQ(c.task.width, 32);
  EXPECT_EQ(c.update_epochs, 3);
  EXPECT_EQ(c.shards, 2);  // not given: the 3D default
  EXPECT_THROW(config_from_json({{"task", "4d"}}), std::invalid_argument);
}

}  // namespace
}  // namespace relnav
