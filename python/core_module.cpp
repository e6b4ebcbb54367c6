// relnav._core: the C++ envs for Python. Observations are written straight
// into NumPy arrays that own their memory (no copy after the env's own
// buffers), in the worker threads, with the GIL released while envs step. The
// Gymnasium-shaped classes around these live in relnav/envs.py.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/base/system_memory.h"
#include "sim/env/batched_env.h"
#include "sim/env/evaluation.h"
#include "sim/base/rng.h"
#include "sim/task/task_config.h"
#include "sim/base/limits.h"

namespace py = pybind11;

namespace relnav {
namespace {

TaskConfig task_config_from(const std::map<std::string, std::string>& values) {
  TaskConfig cfg;
  if (auto it = values.find("task"); it != values.end()) set_task_config_value(&cfg, "task", it->second);
  for (const auto& [key, value] : values)
    if (key != "task") set_task_config_value(&cfg, key, value);
  cfg.validate();
  return cfg;
}

py::dict spec_dict(const EnvSpec& s) {
  py::dict d;
  d["task"] = s.task;
  d["width"] = s.width;
  d["height"] = s.height;
  d["has_depth"] = s.has_depth;
  d["action_names"] = s.action_names;
  d["categories"] = s.vocabulary.categories;
  std::vector<std::string> relations, node_types;
  for (int r = 0; r < kNumEdgeTypes; ++r) relations.emplace_back(edge_type_name(static_cast<EdgeType>(r)));
  for (int t = 0; t < kNumNodeTypes; ++t) node_types.emplace_back(node_type_name(static_cast<NodeType>(t)));
  d["relations"] = relations;
  d["node_types"] = node_types;
  d["node_feature_dim"] = kNodeFeatureDim;
  d["max_episode_steps"] = s.max_episode_steps;
  d["max_nodes"] = s.max_nodes;
  d["max_edges"] = s.max_edges;
  d["goal_has_room"] = s.goal_has_room;
  return d;
}

template <typename T>
T* data_of(py::array_t<T>& a) {
  return a.mutable_data();
}

// One batch of observations as arrays, leading dimension n (dropped when
// `batched` is false). Allocated with the GIL held; fill() runs without it.
class ObservationArrays {
 public:
  ObservationArrays(const EnvSpec& s, int n, bool batched)
      : spec_(s), h_(s.height), w_(s.width), nn_(s.max_nodes), ne_(s.max_edges), goal_parts_(s.goal_has_room ? 4 : 3) {
    auto shape = [&](std::vector<py::ssize_t> dims) {
      if (batched) dims.insert(dims.begin(), n);
      return dims;
    };
    rgb_ = py::array_t<uint8_t>(shape({h_, w_, 3}));
    if (s.has_depth) depth_ = py::array_t<float>(shape({h_, w_}));
    goal_ = py::array_t<int64_t>(shape({goal_parts_}));
    node_category_ = py::array_t<int64_t>(shape({nn_}));
    node_type_ = py::array_t<int64_t>(shape({nn_}));
    node_features_ = py::array_t<float>(shape({nn_, kNodeFeatureDim}));
    node_mask_ = py::array_t<bool>(shape({nn_}));
    edge_index_ = py::array_t<int64_t>(shape({2, ne_}));
    edge_type_ = py::array_t<int64_t>(shape({ne_}));
    edge_mask_ = py::array_t<bool>(shape({ne_}));
    p_.rgb = data_of(rgb_);
    p_.depth = s.has_depth ? data_of(depth_) : nullptr;
    p_.goal = data_of(goal_);
    p_.node_category = data_of(node_category_);
    p_.node_type = data_of(node_type_);
    p_.node_features = data_of(node_features_);
    p_.node_mask = data_of(node_mask_);
    p_.edge_index = data_of(edge_index_);
    p_.edge_type = data_of(edge_type_);
    p_.edge_mask = data_of(edge_mask_);
  }

  // Asks each env of `batch` to draw its frames straight into its slot of
  // rgb (Env::set_rgb_target); fill() leaves the slots of those that do.
  void draw_into(BatchedEnv* batch) {
    drawn_.assign(static_cast<size_t>(batch->size()), 0);
    for (int i = 0; i < batch->size(); ++i) drawn_[static_cast<size_t>(i)] = batch->env(i).set_rgb_target(rgb_slot(i));
  }
  // The arrays, once handed out, are not for the caller to write.
  void set_read_only() {
    for (py::array a : {py::array(rgb_), py::array(goal_), py::array(node_category_), py::array(node_type_),
                        py::array(node_features_), py::array(node_mask_), py::array(edge_index_),
                        py::array(edge_type_), py::array(edge_mask_)})
      a.attr("setflags")(py::arg("write") = false);
    if (spec_.has_depth) depth_.attr("setflags")(py::arg("write") = false);
  }
  uint8_t* rgb_slot(int i) const { return p_.rgb + static_cast<size_t>(i) * static_cast<size_t>(h_ * w_ * 3); }

  // Writes observation o into slot i; every element, padding included.
  void fill(int i, const Observation& o) const {
    const size_t k = static_cast<size_t>(i);
    const size_t pixels = static_cast<size_t>(h_) * static_cast<size_t>(w_);
    if (k >= drawn_.size() || !drawn_[k]) {
      if (o.rgb.height != h_ || o.rgb.width != w_ || o.rgb.channels != 3)
        throw std::logic_error("observation image is not the spec's size");
      std::memcpy(rgb_slot(i), o.rgb.data.data(), pixels * 3);
    }
    if (p_.depth) {
      if (o.depth.data.size() != pixels) throw std::logic_error("observation depth is not the spec's size");
      std::memcpy(p_.depth + k * pixels, o.depth.data.data(), pixels * sizeof(float));
    }
    int64_t* goal = p_.goal + k * static_cast<size_t>(goal_parts_);
    goal[0] = static_cast<int64_t>(o.goal.relation);
    goal[1] = o.goal.target_category;
    goal[2] = o.goal.reference_category;
    if (goal_parts_ == 4) goal[3] = o.goal.room_category;

    const SceneGraph& g = o.graph;
    if (g.num_nodes() > nn_ || g.num_edges() > ne_)
      throw std::logic_error("scene graph of " + std::to_string(g.num_nodes()) + " nodes and " +
                             std::to_string(g.num_edges()) + " edges is over the spec's bounds " +
                             std::to_string(nn_) + " and " + std::to_string(ne_));
    const size_t n0 = k * static_cast<size_t>(nn_), e0 = k * static_cast<size_t>(ne_);
    for (int v = 0; v < nn_; ++v) {
      const size_t j = n0 + static_cast<size_t>(v);
      float* f = p_.node_features + j * kNodeFeatureDim;
      if (v < g.num_nodes()) {
        const Node& nd = g.nodes[static_cast<size_t>(v)];
        p_.node_category[j] = nd.category;
        p_.node_type[j] = static_cast<int64_t>(nd.type);
        std::copy(nd.position.begin(), nd.position.end(), f);
        std::copy(nd.size.begin(), nd.size.end(), f + 3);
        p_.node_mask[j] = true;
      } else {
        p_.node_category[j] = 0;
        p_.node_type[j] = 0;
        std::fill(f, f + kNodeFeatureDim, 0.f);
        p_.node_mask[j] = false;
      }
    }
    int64_t* src = p_.edge_index + k * 2 * static_cast<size_t>(ne_);
    int64_t* dst = src + ne_;
    for (int e = 0; e < ne_; ++e) {
      const size_t j = e0 + static_cast<size_t>(e);
      const bool real = e < g.num_edges();
      const Edge ed = real ? g.edges[static_cast<size_t>(e)] : Edge{};
      src[e] = real ? ed.src : 0;
      dst[e] = real ? ed.dst : 0;
      p_.edge_type[j] = real ? static_cast<int64_t>(ed.type) : 0;
      p_.edge_mask[j] = real;
    }
  }

  // True when nothing but this object refers to any of the arrays (the
  // caller dropped them, and no view or tensor keeps them): safe to refill.
  bool unshared() const {
    for (const py::handle& a : {py::handle(rgb_), py::handle(goal_), py::handle(node_category_),
                                py::handle(node_type_), py::handle(node_features_), py::handle(node_mask_),
                                py::handle(edge_index_), py::handle(edge_type_), py::handle(edge_mask_)})
      if (a.ref_count() != 1) return false;
    return !spec_.has_depth || depth_.ref_count() == 1;
  }

  py::dict dict() const {
    py::dict d;
    d["rgb"] = rgb_;
    if (spec_.has_depth) d["depth"] = depth_;
    d["goal"] = goal_;
    d["node_category"] = node_category_;
    d["node_type"] = node_type_;
    d["node_features"] = node_features_;
    d["node_mask"] = node_mask_;
    d["edge_index"] = edge_index_;
    d["edge_type"] = edge_type_;
    d["edge_mask"] = edge_mask_;
    return d;
  }

 private:
  struct Pointers {
    uint8_t* rgb;
    float* depth;
    int64_t* goal;
    int64_t* node_category;
    int64_t* node_type;
    float* node_features;
    bool* node_mask;
    int64_t* edge_index;
    int64_t* edge_type;
    bool* edge_mask;
  };
  const EnvSpec& spec_;
  py::ssize_t h_, w_, nn_, ne_, goal_parts_;
  py::array_t<uint8_t> rgb_;
  py::array_t<float> depth_;
  py::array_t<int64_t> goal_, node_category_, node_type_;
  py::array_t<float> node_features_;
  py::array_t<bool> node_mask_;
  py::array_t<int64_t> edge_index_, edge_type_;
  py::array_t<bool> edge_mask_;
  Pointers p_{};
  std::vector<uint8_t> drawn_;  // env i draws its frames into its rgb slot
};

// What an episode's end reports (Gymnasium's info), as Python scalars.
py::dict end_info(const EnvSpec& spec, const EpisodeInfo& info) {
  py::dict d;
  d["success"] = info.success;
  d["episode_steps"] = info.episode_steps;
  d["num_distractors"] = info.num_distractors;
  d["outcome"] = outcome_name(info.outcome);
  if (spec.has_navigation) {
    d["spl"] = info.spl;
    d["shortest_path"] = info.shortest_path;
    d["path_length"] = info.path_length;
    if (spec.goal_has_room) {
      d["rooms_entered"] = info.rooms_entered;
      d["goal_room_entered"] = info.goal_room_entered;
    }
  } else {
    d["correct_action"] = info.correct_action;
  }
  return d;
}

void check_action(const EnvSpec& spec, int64_t action, const std::string& where) {
  if (action < 0 || action >= spec.num_actions())
    throw std::invalid_argument("action " + std::to_string(action) + where + " is outside 0.." +
                                std::to_string(spec.num_actions() - 1) + " (" + spec.task + " task actions)");
}

// One call at a time per env: the GIL is released while envs step, so a
// second Python thread could otherwise enter the same env.
class OneCallAtATime {
 public:
  explicit OneCallAtATime(std::mutex* m) : lock_(*m, std::try_to_lock) {
    if (!lock_.owns_lock()) throw std::runtime_error("the env is busy in another thread's call");
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// Copies each env's observation into `arrays` as its worker finishes it, for
// the guard's lifetime.
class FillWhileStepping {
 public:
  FillWhileStepping(BatchedEnv* batch, const ObservationArrays* arrays) : batch_(batch) {
    batch_->set_after_each([batch, arrays](int i) { arrays->fill(i, batch->observation(i)); });
  }
  ~FillWhileStepping() { batch_->set_after_each({}); }
  FillWhileStepping(const FillWhileStepping&) = delete;
  FillWhileStepping& operator=(const FillWhileStepping&) = delete;

 private:
  BatchedEnv* batch_;
};

// One env. A seed given to reset is the episode's own seed (the episode
// `relnav env2d --seed S` writes) and seeds the stream that later seedless
// resets draw from; a first reset without a seed is seed 0.
class PyEnv {
 public:
  explicit PyEnv(const std::map<std::string, std::string>& config)
      : cfg_(task_config_from(config)), env_(cfg_.make_env()) {}

  py::dict spec() const { return spec_dict(env_->spec()); }
  std::string config_json() const { return task_config_json(); }

  py::tuple reset(std::optional<uint64_t> seed) {
    OneCallAtATime guard(&busy_);
    if (!seed && !started_) seed = 0;
    started_ = true;
    if (seed) rng_.reseed(derive_seed(*seed, 0));
    episode_seed_ = seed ? *seed : rng_.next_u64() >> 1;
    ObservationArrays arrays(env_->spec(), 1, false);
    {
      py::gil_scoped_release nogil;
      arrays.fill(0, env_->reset(episode_seed_));
    }
    py::dict info;
    info["episode_seed"] = episode_seed_;
    info["goal_text"] = env_->observation().goal.text;
    return py::make_tuple(arrays.dict(), info);
  }

  py::tuple step(int64_t action) {
    OneCallAtATime guard(&busy_);
    check_action(env_->spec(), action, "");
    ObservationArrays arrays(env_->spec(), 1, false);
    StepOutput out;
    {
      py::gil_scoped_release nogil;
      out = env_->step(static_cast<int>(action));
      arrays.fill(0, *out.observation);
    }
    py::dict info = out.done ? end_info(env_->spec(), out.info) : py::dict();
    info["episode_seed"] = episode_seed_;
    const bool truncated = out.done && out.truncated;
    return py::make_tuple(arrays.dict(), static_cast<double>(out.reward), out.done && !truncated, truncated, info);
  }

  py::array_t<uint8_t> render() const {
    const ImageU8& rgb = env_->observation().rgb;
    py::array_t<uint8_t> a({rgb.height, rgb.width, 3});
    std::memcpy(a.mutable_data(), rgb.data.data(), rgb.data.size());
    return a;
  }

 private:
  std::string task_config_json() const {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& k : task_config_keys()) j[k.key] = k.get(cfg_);
    return j.dump();
  }

  TaskConfig cfg_;
  std::unique_ptr<Env> env_;
  Rng rng_;
  std::mutex busy_;
  bool started_ = false;
  uint64_t episode_seed_ = 0;
};

// N envs over BatchedEnv with Gymnasium's next-step autoreset: an env whose
// episode ended in the last step starts its next one in this step, its action
// ignored. Sub-env i seeded with s plays what PyEnv seeded with s plays.
// num_envs envs of `spec` against the memory this machine has left: a
// ValueError before any is made.
void check_envs_fit(const EnvSpec& spec, int num_envs) {
  const double need = num_envs * env_memory_estimate(spec);
  check_memory_fits(need, std::to_string(num_envs) + " envs of " + std::to_string(spec.width) + " x " +
                              std::to_string(spec.height) + " need");
}

class PyVecEnv {
 public:
  // copy=false: every call returns the same read-only arrays, rewritten in
  // place by the next call, with frames drawn straight into them.
  PyVecEnv(const std::map<std::string, std::string>& config, int num_envs, int num_threads, bool copy) {
    const TaskConfig cfg = task_config_from(config);
    if (num_envs < 1 || num_envs > kMaxEnvs)
      throw std::invalid_argument("num_envs must be 1.." + std::to_string(kMaxEnvs) + ", not " +
                                  std::to_string(num_envs));
    if (num_threads < 0 || num_threads > kMaxThreads)
      throw std::invalid_argument("num_threads must be 0.." + std::to_string(kMaxThreads) + " (0: one per core), not " +
                                  std::to_string(num_threads));
    check_envs_fit(cfg.spec(), num_envs);
    batch_ = std::make_unique<BatchedEnv>(
        num_envs, [cfg](int) { return cfg.make_env(); }, 0, num_threads, kManualReset);
    restart_.assign(static_cast<size_t>(num_envs), 0);
    actions_.assign(static_cast<size_t>(num_envs), 0);
    if (!copy) {
      views_ = std::make_unique<ObservationArrays>(batch_->spec(), num_envs, true);
      views_->draw_into(batch_.get());
      views_->set_read_only();
    }
  }

  int num_envs() const { return batch_->size(); }
  int num_threads() const { return batch_->num_threads(); }
  py::dict spec() const { return spec_dict(batch_->spec()); }

  // Arrays for the next observation batch: a set from an earlier call that
  // the caller no longer holds, else a new one (at most kKept are kept).
  const ObservationArrays& next_arrays() {
    if (views_) return *views_;
    for (auto& a : kept_)
      if (a->unshared()) return *a;
    kept_.insert(kept_.begin(), std::make_unique<ObservationArrays>(batch_->spec(), num_envs(), true));
    if (kept_.size() > kKept) kept_.pop_back();
    return *kept_.front();
  }

  py::tuple reset(const std::vector<uint64_t>& seeds) {
    OneCallAtATime guard(&busy_);
    const int n = num_envs();
    if (static_cast<int>(seeds.size()) != n)
      throw std::invalid_argument(std::to_string(seeds.size()) + " seeds for " + std::to_string(n) + " envs");
    std::vector<uint64_t> rng_seeds;
    for (uint64_t s : seeds) rng_seeds.push_back(derive_seed(s, 0));
    std::vector<int> ids(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) ids[static_cast<size_t>(i)] = i;
    const ObservationArrays& arrays = next_arrays();
    {
      py::gil_scoped_release nogil;
      batch_->reseed(rng_seeds);
      FillWhileStepping fill(batch_.get(), &arrays);
      batch_->reset(ids, seeds);
    }
    std::fill(restart_.begin(), restart_.end(), 0);
    return py::make_tuple(arrays.dict(), seed_info());
  }

  // Every env starts its next episode from its own stream.
  py::tuple reset_streams() {
    OneCallAtATime guard(&busy_);
    const ObservationArrays& arrays = next_arrays();
    {
      py::gil_scoped_release nogil;
      FillWhileStepping fill(batch_.get(), &arrays);
      batch_->reset();
    }
    std::fill(restart_.begin(), restart_.end(), 0);
    return py::make_tuple(arrays.dict(), seed_info());
  }

  py::tuple step(py::array_t<int64_t, py::array::c_style | py::array::forcecast> actions) {
    OneCallAtATime guard(&busy_);
    const int n = num_envs();
    if (actions.ndim() != 1 || actions.shape(0) != n)
      throw std::invalid_argument("actions must have shape (" + std::to_string(n) + ",), not " + shape_text(actions));
    const EnvSpec& spec = batch_->spec();
    const int64_t* a = actions.data();
    for (int i = 0; i < n; ++i) {
      if (restart_[static_cast<size_t>(i)]) continue;  // ignored: the env starts its next episode
      check_action(spec, a[i], " for env " + std::to_string(i));
      actions_[static_cast<size_t>(i)] = static_cast<int>(a[i]);
    }
    const ObservationArrays& arrays = next_arrays();
    py::array_t<float> reward(n);
    py::array_t<bool> terminated(n), truncated(n);
    {
      py::gil_scoped_release nogil;
      FillWhileStepping fill(batch_.get(), &arrays);
      batch_->step_or_restart(actions_, restart_);
    }
    float* r = reward.mutable_data();
    bool* term = terminated.mutable_data();
    bool* trunc = truncated.mutable_data();
    py::dict info = seed_info();
    std::vector<uint8_t> ended(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const StepOutput& o = batch_->output(i);
      const auto k = static_cast<size_t>(i);
      r[i] = o.reward;
      trunc[i] = o.done && o.truncated;
      term[i] = o.done && !o.truncated;
      ended[k] = o.done ? 1 : 0;
    }
    add_end_info(&info, ended);
    restart_ = ended;
    return py::make_tuple(arrays.dict(), reward, terminated, truncated, info);
  }

  py::list render() const {
    py::list frames;
    const EnvSpec& spec = batch_->spec();
    for (int i = 0; i < num_envs(); ++i) {
      const ImageU8& rgb = batch_->observation(i).rgb;
      if (views_ && rgb.empty()) {  // drawn into the views
        py::array_t<uint8_t> a({spec.height, spec.width, 3});
        std::memcpy(a.mutable_data(), views_->rgb_slot(i), a.nbytes());
        frames.append(a);
        continue;
      }
      py::array_t<uint8_t> a({rgb.height, rgb.width, 3});
      std::memcpy(a.mutable_data(), rgb.data.data(), rgb.data.size());
      frames.append(a);
    }
    return frames;
  }

 private:
  static std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) s += std::to_string(a.shape(d)) + (a.ndim() == 1 ? "," : d + 1 < a.ndim() ? ", " : "");
    return s + ")";
  }

  py::dict seed_info() const {
    const int n = num_envs();
    py::array_t<uint64_t> seeds(n);
    py::array_t<bool> all(n);
    for (int i = 0; i < n; ++i) {
      seeds.mutable_data()[i] = batch_->episode_seed(i);
      all.mutable_data()[i] = true;
    }
    py::dict d;
    d["episode_seed"] = seeds;
    d["_episode_seed"] = all;
    return d;
  }

  // Gymnasium's vector info: a value array and a "_key" mask per key, set
  // where the env's episode ended in this step.
  void add_end_info(py::dict* info, const std::vector<uint8_t>& ended) const {
    const int n = num_envs();
    const bool nav = batch_->spec().has_navigation;
    py::array_t<bool> mask(n), success(n), goal_room(n);
    py::array_t<int64_t> steps(n), distractors(n), correct(n), rooms(n);
    py::array_t<double> spl(n), shortest(n), path(n);
    for (int i = 0; i < n; ++i) {
      const EpisodeInfo& e = batch_->output(i).info;
      const bool end = ended[static_cast<size_t>(i)] != 0;
      mask.mutable_data()[i] = end;
      success.mutable_data()[i] = end && e.success;
      steps.mutable_data()[i] = end ? e.episode_steps : 0;
      distractors.mutable_data()[i] = end ? e.num_distractors : 0;
      correct.mutable_data()[i] = end ? e.correct_action : 0;
      spl.mutable_data()[i] = end ? e.spl : 0;
      shortest.mutable_data()[i] = end ? e.shortest_path : 0;
      path.mutable_data()[i] = end ? e.path_length : 0;
      rooms.mutable_data()[i] = end ? e.rooms_entered : 0;
      goal_room.mutable_data()[i] = end && e.goal_room_entered;
    }
    auto put = [&](const char* key, const py::object& value) {
      (*info)[key] = value;
      (*info)[py::str(std::string("_") + key)] = mask;
    };
    put("success", success);
    put("episode_steps", steps);
    put("num_distractors", distractors);
    if (nav) {
      put("spl", spl);
      put("shortest_path", shortest);
      put("path_length", path);
      if (batch_->spec().goal_has_room) {
        put("rooms_entered", rooms);
        put("goal_room_entered", goal_room);
      }
    } else {
      put("correct_action", correct);
    }
  }

  static constexpr size_t kKept = 3;
  std::unique_ptr<BatchedEnv> batch_;
  std::vector<std::unique_ptr<ObservationArrays>> kept_;
  std::unique_ptr<ObservationArrays> views_;  // copy=false
  std::mutex busy_;
  std::vector<uint8_t> restart_;
  std::vector<int> actions_;
};

// The same next-step-autoreset loop as PyVecEnv.step, all in C++ and without
// the arrays: the reference the Python vector env's speed is measured against.
double batched_steps_per_second(const std::map<std::string, std::string>& config, int num_envs,
                                int num_threads, int steps, uint64_t seed) {
  const TaskConfig cfg = task_config_from(config);
  if (num_envs < 1 || num_envs > kMaxEnvs || num_threads < 0 || num_threads > kMaxThreads || steps < 1)
    throw std::invalid_argument("num_envs must be 1.." + std::to_string(kMaxEnvs) + ", num_threads 0.." + std::to_string(kMaxThreads) +
                                ", steps at least 1");
  py::gil_scoped_release nogil;
  BatchedEnv batch(num_envs, [&cfg](int) { return cfg.make_env(); }, seed, num_threads, kManualReset);
  batch.reset();
  const int n = num_envs;
  const int num_actions = batch.spec().num_actions();
  Rng rng(seed);
  std::vector<int> actions(static_cast<size_t>(n));
  std::vector<uint8_t> restart(static_cast<size_t>(n), 0);
  const auto start = std::chrono::steady_clock::now();
  for (int t = 0; t < steps; ++t) {
    for (int& a : actions) a = static_cast<int>(rng.uniform_int(0, num_actions - 1));
    const auto& out = batch.step_or_restart(actions, restart);
    for (int i = 0; i < n; ++i) restart[static_cast<size_t>(i)] = out[static_cast<size_t>(i)].done ? 1 : 0;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return static_cast<double>(steps) * n / s;
}

}  // namespace
}  // namespace relnav

PYBIND11_MODULE(_core, m) {
  using namespace relnav;
  m.doc() = "relnav's C++ envs (use the relnav package, not this module)";
  py::class_<PyEnv>(m, "Env")
      .def(py::init<const std::map<std::string, std::string>&>(), py::arg("config"))
      .def("spec", &PyEnv::spec)
      .def("config_json", &PyEnv::config_json)
      .def("reset", &PyEnv::reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::step, py::arg("action"))
      .def("render", &PyEnv::render);
  py::class_<PyVecEnv>(m, "VecEnv")
      .def(py::init<const std::map<std::string, std::string>&, int, int, bool>(), py::arg("config"), py::arg("num_envs"),
           py::arg("num_threads"), py::arg("copy") = true)
      .def_property_readonly("num_envs", &PyVecEnv::num_envs)
      .def_property_readonly("num_threads", &PyVecEnv::num_threads)
      .def("spec", &PyVecEnv::spec)
      .def("reset", &PyVecEnv::reset, py::arg("seeds"))
      .def("reset_streams", &PyVecEnv::reset_streams)
      .def("step", &PyVecEnv::step, py::arg("actions"))
      .def("render", &PyVecEnv::render);
  m.def("batched_steps_per_second", &batched_steps_per_second, py::arg("config"), py::arg("num_envs"),
        py::arg("num_threads"), py::arg("steps"), py::arg("seed") = 0);
  m.def("task_keys", [] {
    std::vector<std::string> keys;
    for (const auto& k : task_config_keys()) keys.emplace_back(k.key);
    return keys;
  });
  // Each key's type, from its default's JSON type: what a keyword must be.
  m.def("task_key_kinds", [] {
    std::vector<std::pair<std::string, std::string>> kinds;
    const TaskConfig defaults;
    for (const auto& k : task_config_keys()) {
      const auto v = k.get(defaults);
      kinds.emplace_back(k.key, v.is_boolean() ? "bool" : v.is_number_integer() ? "int" : v.is_number() ? "float" : "string");
    }
    return kinds;
  });
}
