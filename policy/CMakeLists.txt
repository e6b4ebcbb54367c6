# Encoders, HGT, pooling and PPO on LibTorch. The only folder that sees LibTorch.
add_library(relnav_policy
  graph_batch.cpp
  scatter.cpp
  resnet.cpp
  hgt.cpp
  pooling.cpp
  model.cpp
  ppo.cpp
  train_config.cpp
  checkpoint.cpp
  resume_state.cpp
  trainer.cpp
  evaluate.cpp
  torch_runtime.cpp
  distributed.cpp)
target_include_directories(relnav_policy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(relnav_policy
  PUBLIC relnav_graph relnav_base relnav_env relnav_task ${TORCH_LIBRARIES}
  PRIVATE relnav_warnings OpenMP::OpenMP_CXX)
target_precompile_headers(relnav_policy PRIVATE pch.h)
