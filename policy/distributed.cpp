#include "policy/distributed.h"

#include "sim/base/env_var.h"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <future>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace relnav {

namespace {

using Clock = std::chrono::steady_clock;

std::chrono::milliseconds millis(double s) { return std::chrono::milliseconds(static_cast<int64_t>(s * 1000.0)); }

// c10 messages carry a C++ backtrace after the first line.
std::string first_line(const char* what) {
  std::string s(what);
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

bool loopback(const std::string& host) { return host == "localhost" || host.rfind("127.", 0) == 0; }

// While one lives, what is written to stderr (c10d's and Gloo's own log
// lines during the rendezvous) goes to a temporary file instead: relnav's
// errors are one line, its own. Process-wide and counted, as workers may be
// threads of one process (the tests): the first redirects, the last restores.
class StderrHeld {
 public:
  StderrHeld() {
    std::lock_guard<std::mutex> lock(mu());
    if (holders()++ > 0) return;
    std::fflush(stderr);
    file() = std::tmpfile();
    saved() = file() ? ::dup(STDERR_FILENO) : -1;
    if (saved() >= 0) ::dup2(::fileno(file()), STDERR_FILENO);
  }
  ~StderrHeld() { release(); }
  void release() {
    std::lock_guard<std::mutex> lock(mu());
    if (released_) return;
    released_ = true;
    if (--holders() > 0 || saved() < 0) return;
    std::fflush(stderr);
    ::dup2(saved(), STDERR_FILENO);
    ::close(saved());
    saved() = -1;
    std::fclose(file());
    file() = nullptr;
  }
  StderrHeld(const StderrHeld&) = delete;
  StderrHeld& operator=(const StderrHeld&) = delete;
  // Where a line for the user goes meanwhile.
  static int real_stderr() { return saved() >= 0 ? saved() : STDERR_FILENO; }

 private:
  static std::mutex& mu() {
    static std::mutex m;
    return m;
  }
  static int& holders() {
    static int n = 0;
    return n;
  }
  static int& saved() {
    static int fd = -1;
    return fd;
  }
  static std::FILE*& file() {
    static std::FILE* f = nullptr;
    return f;
  }
  bool released_ = false;
};

// A thread of c10d's own that throws (a peer speaking another protocol makes
// the store's reader do so) ends the process through std::terminate: while a
// rendezvous runs, that is its one error line and exit status 2, not an abort.
char g_joining_what[512];
void joining_terminated() {
  const int fd = StderrHeld::real_stderr();
  const std::string line = std::string("relnav: error: ") + g_joining_what +
                           " failed: c10d ended on an error of its own (is MASTER_ADDR:MASTER_PORT a relnav rank 0?)\n";
  (void)!::write(fd, line.data(), line.size());
  std::_Exit(2);
}

}  // namespace

void DistConfig::validate() const {
  if (world_size < 1 || world_size > 4096)
    throw std::invalid_argument("world_size must be in 1..4096, got " + std::to_string(world_size));
  if (rank < 0 || rank >= world_size)
    throw std::invalid_argument("rank must be in 0.." + std::to_string(world_size - 1) + ", got " + std::to_string(rank));
  if (local_world_size < 1 || local_world_size > world_size)
    throw std::invalid_argument("local_world_size must be in 1.." + std::to_string(world_size) + ", got " +
                                std::to_string(local_world_size));
  if (local_rank < 0 || local_rank >= local_world_size)
    throw std::invalid_argument("local_rank must be in 0.." + std::to_string(local_world_size - 1) + ", got " +
                                std::to_string(local_rank));
  if (master_port < 1 || master_port > 65535)
    throw std::invalid_argument("master_port must be in 1..65535, got " + std::to_string(master_port));
  if (world_size > 1 && master_addr.empty()) throw std::invalid_argument("master_addr is empty");
  if (!(timeout_s >= 1 && timeout_s <= 86400))
    throw std::invalid_argument("the distributed timeout must be in 1..86400 s, got " + std::to_string(timeout_s));
}

DistConfig DistConfig::from_env() {
  DistConfig c;
  c.world_size = static_cast<int>(env_int("WORLD_SIZE", 1, 1, 4096));
  c.rank = static_cast<int>(env_int("RANK", 0, 0, c.world_size - 1));
  c.local_world_size = static_cast<int>(env_int("LOCAL_WORLD_SIZE", c.world_size, 1, c.world_size));
  c.local_rank = static_cast<int>(env_int("LOCAL_RANK", c.rank % c.local_world_size, 0, c.local_world_size - 1));
  c.master_port = static_cast<int>(env_int("MASTER_PORT", c.master_port, 1, 65535));
  c.timeout_s = static_cast<double>(env_int("RELNAV_DIST_TIMEOUT", 300, 1, 86400));
  if (const char* a = std::getenv("MASTER_ADDR")) c.master_addr = a;
  if (c.world_size > 1 && std::getenv("RANK") == nullptr)
    throw std::invalid_argument("environment variable WORLD_SIZE=" + std::to_string(c.world_size) +
                                " is set but RANK is not");
  c.validate();
  return c;
}

DistConfig DistConfig::on_this_host(int rank, int world_size, int port) {
  DistConfig c;
  c.rank = rank;
  c.world_size = world_size;
  c.local_rank = rank;
  c.local_world_size = world_size;
  c.master_port = port;
  return c;
}

struct ProcessGroup::Impl {
  c10::intrusive_ptr<c10d::Store> store;  // the gather keys
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
};

namespace {

// What a rendezvous makes, shared with the thread that makes it: a join past
// the deadline leaves that thread (blocked in c10d, which cannot be
// cancelled) its own state rather than the ProcessGroup's.
struct Joined {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
};

// The store, then the Gloo group; throws what c10d throws.
void join(const DistConfig& cfg, Joined* out) {
  c10d::TCPStoreOptions so;
  so.port = static_cast<std::uint16_t>(cfg.master_port);
  so.isServer = cfg.rank == 0;
  so.numWorkers = static_cast<std::size_t>(cfg.world_size);
  so.waitWorkers = true;
  so.timeout = millis(cfg.timeout_s);
  auto tcp = c10::make_intrusive<c10d::TCPStore>(cfg.master_addr, so);
  out->store = c10::make_intrusive<c10d::PrefixStore>("relnav", tcp);
  auto opts = c10d::ProcessGroupGloo::Options::create(millis(cfg.timeout_s));  // every collective's too
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"))
    opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
  else if (loopback(cfg.master_addr))
    opts->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
  else
    opts->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
  opts->threads = 1;
  out->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(c10::make_intrusive<c10d::PrefixStore>("gloo", tcp), cfg.rank,
                                                        cfg.world_size, opts);
}

}  // namespace

ProcessGroup::ProcessGroup(const DistConfig& cfg) : cfg_(cfg), impl_(std::make_unique<Impl>()) {
  cfg_.validate();
  const std::string where = "joining the process group at " + cfg_.master_addr + ":" + std::to_string(cfg_.master_port);
  StderrHeld quiet;
  std::snprintf(g_joining_what, sizeof g_joining_what, "distributed training, worker %d of %d: %s", cfg_.rank,
                cfg_.world_size, where.c_str());
  const std::terminate_handler before = std::set_terminate(joining_terminated);
  // One deadline for the whole rendezvous: c10d's own timeouts add up (the
  // store's, then Gloo's), and a connect to a listener that never answers
  // does not time out at all.
  auto joined = std::make_shared<Joined>();
  auto done = std::make_shared<std::promise<void>>();
  std::future<void> result = done->get_future();
  std::thread([cfg = cfg_, joined, done] {
    try {
      join(cfg, joined.get());
      done->set_value();
    } catch (...) {
      done->set_exception(std::current_exception());
    }
  }).detach();
  const bool in_time = result.wait_for(millis(cfg_.timeout_s)) == std::future_status::ready;
  std::set_terminate(before);
  quiet.release();
  if (!in_time) fail(where, std::runtime_error("no answer"));
  try {
    result.get();
  } catch (const std::exception& e) {
    fail(where, e);
  }
  impl_->store = joined->store;
  impl_->pg = joined->pg;
}

ProcessGroup::~ProcessGroup() = default;

void ProcessGroup::fail(const std::string& what, const std::exception& e) const {
  throw std::runtime_error("distributed training, worker " + std::to_string(cfg_.rank) + " of " +
                           std::to_string(cfg_.world_size) + ": " + what +
                           " failed (a worker died or did not answer within " +
                           std::to_string(static_cast<long long>(cfg_.timeout_s)) + " s): " + first_line(e.what()));
}

void ProcessGroup::allreduce_sum(torch::Tensor& t, const char* what) {
  const auto t0 = Clock::now();
  try {
    std::vector<at::Tensor> v{t};
    impl_->pg->allreduce(v)->wait();
  } catch (const std::exception& e) {
    fail(std::string("the all-reduce of ") + what, e);
  }
  collective_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
}

void ProcessGroup::broadcast(torch::Tensor& t, int root, const char* what) {
  const auto t0 = Clock::now();
  try {
    std::vector<at::Tensor> v{t};
    c10d::BroadcastOptions o;
    o.rootRank = root;
    impl_->pg->broadcast(v, o)->wait();
  } catch (const std::exception& e) {
    fail(std::string("the broadcast of ") + what, e);
  }
  collective_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<std::string> ProcessGroup::gather(const std::string& mine, const std::string& tag) {
  std::vector<std::string> all;
  try {
    if (cfg_.rank != 0) {
      impl_->store->set(tag + "/" + std::to_string(cfg_.rank), std::vector<uint8_t>(mine.begin(), mine.end()));
      return all;
    }
    all.push_back(mine);
    for (int r = 1; r < cfg_.world_size; ++r) {
      const std::string key = tag + "/" + std::to_string(r);
      const std::vector<uint8_t> v = impl_->store->get(key);
      all.emplace_back(v.begin(), v.end());
      impl_->store->deleteKey(key);
    }
  } catch (const std::exception& e) {
    fail("gathering " + tag, e);
  }
  return all;
}

void average_gradients(ProcessGroup& pg, PolicyModel& model) {
  const auto params = model->parameters();
  std::vector<torch::Tensor> flat;
  flat.reserve(params.size());
  for (const auto& p : params)
    flat.push_back(p.grad().defined() ? p.grad().reshape({-1}) : torch::zeros({p.numel()}, p.options()));
  torch::Tensor buf = torch::cat(flat);
  pg.allreduce_sum(buf, "the gradients");
  buf.div_(static_cast<double>(pg.size()));
  int64_t at = 0;
  for (auto p : params) {
    const torch::Tensor g = buf.slice(0, at, at + p.numel()).view_as(p);
    at += p.numel();
    if (p.grad().defined())
      p.mutable_grad().copy_(g);
    else
      p.mutable_grad() = g.clone();
  }
}

void broadcast_weights(ProcessGroup& pg, PolicyModel& model) {
  torch::NoGradGuard ng;
  std::vector<torch::Tensor> all;
  for (const auto& p : model->parameters()) all.push_back(p);
  for (const auto& b : model->buffers())
    if (b.is_floating_point()) all.push_back(b);
  std::vector<torch::Tensor> flat;
  for (const auto& t : all) flat.push_back(t.reshape({-1}).to(torch::kFloat));
  torch::Tensor buf = torch::cat(flat);
  pg.broadcast(buf, 0, "rank 0's weights");
  int64_t at = 0;
  for (auto& t : all) {
    t.copy_(buf.slice(0, at, at + t.numel()).view_as(t));
    at += t.numel();
  }
}

uint64_t weights_digest(PolicyModel& model) {
  uint64_t h = 1469598103934665603ull;
  for (const auto& p : model->named_parameters()) {
    for (char c : p.key()) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    const torch::Tensor c = p.value().detach().contiguous();
    const auto* bytes = static_cast<const unsigned char*>(c.data_ptr());
    for (size_t i = 0; i < static_cast<size_t>(c.nbytes()); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  }
  return h;
}

}  // namespace relnav
