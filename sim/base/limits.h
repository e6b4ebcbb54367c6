// Bounds on settings that every layer checks the same way.
#pragma once

namespace relnav {

// The most threads (LibTorch threads, env-pool threads, runs at once, DD-PPO
// workers) that any setting may ask for.
inline constexpr int kMaxThreads = 256;

// The most envs one batch may step (train's num_envs, the Python vector env).
inline constexpr int kMaxEnvs = 4096;

}  // namespace relnav
