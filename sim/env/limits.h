// Bounds on settings that every layer checks the same way.
#pragma once

namespace relnav {

// The most threads (LibTorch threads, env-pool threads, runs at once, DD-PPO
// workers) that any setting may ask for.
inline constexpr int kMaxThreads = 256;

}  // namespace relnav
