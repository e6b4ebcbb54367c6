// Training across processes (DD-PPO, Wijmans et al. 2020) on LibTorch's own
// c10d: a TCPStore for the rendezvous and ProcessGroupGloo for the
// collectives. The c10d and Gloo headers stay in distributed.cpp.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "policy/model.h"

namespace relnav {

// Where this worker stands in the job, in torchrun's environment convention.
struct DistConfig {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  int local_world_size = 1;  // workers on this machine: they share its cores
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  // A rendezvous or collective that waits longer than this on a peer fails.
  double timeout_s = 300;

  bool enabled() const { return world_size > 1; }
  // Throws std::invalid_argument naming the field at fault.
  void validate() const;
  // RANK, WORLD_SIZE, LOCAL_RANK, LOCAL_WORLD_SIZE, MASTER_ADDR, MASTER_PORT
  // and RELNAV_DIST_TIMEOUT (seconds); none set is a single process. Throws
  // std::invalid_argument naming the variable that does not parse or fit.
  static DistConfig from_env();
  // Worker `rank` of `world_size`, all on this host, meeting at `port`.
  static DistConfig on_this_host(int rank, int world_size, int port);
};

// A joined process group. Every failure (a peer that died, a timeout) is a
// std::runtime_error whose one-line message names this worker and the step.
class ProcessGroup {
 public:
  // Blocks until all world_size workers have joined, and throws past
  // timeout_s, whatever blocks it (the join then goes on in a thread of its
  // own until c10d gives up, which a silent listener may never make it do);
  // c10d's and Gloo's own log lines meanwhile are kept off stderr.
  explicit ProcessGroup(const DistConfig& cfg);
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  int rank() const { return cfg_.rank; }
  int size() const { return cfg_.world_size; }

  // In place; a contiguous float or double CPU tensor. Every rank ends with
  // the same bytes.
  void allreduce_sum(torch::Tensor& t, const char* what);
  void broadcast(torch::Tensor& t, int root, const char* what);
  // Rank 0 gets every rank's string in rank order; the others get {}.
  // `tag` must be unique to the call (it names the store keys).
  std::vector<std::string> gather(const std::string& mine, const std::string& tag);

  // Seconds spent in allreduce_sum and broadcast so far.
  double collective_seconds() const { return collective_s_; }

 private:
  struct Impl;
  [[noreturn]] void fail(const std::string& what, const std::exception& e) const;
  DistConfig cfg_;
  std::unique_ptr<Impl> impl_;
  double collective_s_ = 0;
};

// The parameters' gradients summed over ranks in one flattened all-reduce and
// divided by the world size. A gradient no rank produced reads zero.
void average_gradients(ProcessGroup& pg, PolicyModel& model);
// Parameters and buffers set to rank 0's.
void broadcast_weights(ProcessGroup& pg, PolicyModel& model);
// FNV-1a over every parameter's name and bytes, in registration order: equal
// digests, bitwise equal weights (with overwhelming probability).
uint64_t weights_digest(PolicyModel& model);

}  // namespace relnav
