// Bounds on settings that every layer checks the same way.
#pragma once

namespace relnav {

// The most threads (LibTorch threads, env-pool threads, runs at once, DD-PPO
// workers) that any setting may ask for.
inline constexpr int kMaxThreads = 256;

// The most envs one batch may step (train's num_envs, the Python vector env).
inline constexpr int kMaxEnvs = 4096;

// Training counts (config keys steps, num_steps, update_epochs, sr_window):
// far past any real run, short of what would overflow or never end.
inline constexpr long long kMaxTrainSteps = 1'000'000'000'000LL;
inline constexpr int kMaxRolloutSteps = 1'000'000;
inline constexpr int kMaxUpdateEpochs = 1000;
inline constexpr int kMaxSrWindow = 10'000'000;

}  // namespace relnav
