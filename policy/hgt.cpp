#include "policy/hgt.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "policy/scatter.h"

namespace relnav {

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

void require_index_vector(const torch::Tensor& t, const char* what) {
  require(t.defined() && t.dim() == 1 && t.scalar_type() == torch::kInt64,
          std::string(what) + " must be a 1-D int64 tensor");
}

// Uniform init with the bound nn::Linear uses, for weights stored by hand.
// (rand rather than uniform_: the latter trips a false -Wmaybe-uninitialized
// inside LibTorch's headers in the sanitizer build.)
torch::Tensor uniform_param(std::vector<int64_t> shape, double bound) {
  torch::NoGradGuard no_grad;
  return (torch::rand(shape) * 2 - 1) * bound;
}

// x: [E, H, d] with edges ordered by type, counts per type; w: [Te, H, d, d].
// Returns x[e] @ w[type(e)] per head, in the same edge order.
torch::Tensor per_edge_type(const torch::Tensor& x, const torch::Tensor& w,
                            const std::vector<int64_t>& counts) {
  const std::vector<torch::Tensor> parts = x.split_with_sizes(counts, 0);
  std::vector<torch::Tensor> outs;
  outs.reserve(parts.size());
  for (size_t t = 0; t < parts.size(); ++t)  // [H, E_t, d] @ [H, d, d]
    outs.push_back(
        torch::matmul(parts[t].transpose(0, 1), w[static_cast<int64_t>(t)]).transpose(0, 1));
  return torch::cat(outs, 0);
}

}  // namespace

TypeGroups TypeGroups::make(const torch::Tensor& type, int64_t num_types) {
  require_index_vector(type, "TypeGroups: type");
  require(num_types >= 1, "TypeGroups: num_types must be >= 1");
  // Counting sort on the host: types are tiny integers, so this is one pass
  // that also validates, where argsort would be O(N log N) plus two checks.
  const torch::Tensor t = type.to(torch::kCPU).contiguous();
  const int64_t n = t.numel();
  const int64_t* tp = t.data_ptr<int64_t>();
  TypeGroups g;
  g.counts.assign(static_cast<size_t>(num_types), 0);
  for (int64_t i = 0; i < n; ++i) {
    require(tp[i] >= 0 && tp[i] < num_types, "TypeGroups: type " + std::to_string(tp[i]) +
                                                 " at row " + std::to_string(i) + " outside [0, " +
                                                 std::to_string(num_types) + ")");
    ++g.counts[static_cast<size_t>(tp[i])];
  }
  std::vector<int64_t> next(static_cast<size_t>(num_types), 0);
  for (int64_t k = 1; k < num_types; ++k)
    next[static_cast<size_t>(k)] =
        next[static_cast<size_t>(k - 1)] + g.counts[static_cast<size_t>(k - 1)];
  torch::Tensor perm = torch::empty({n}, torch::kInt64);
  torch::Tensor inv = torch::empty({n}, torch::kInt64);
  int64_t* pp = perm.data_ptr<int64_t>();
  int64_t* ip = inv.data_ptr<int64_t>();
  for (int64_t i = 0; i < n; ++i) {
    const int64_t pos = next[static_cast<size_t>(tp[i])]++;
    pp[pos] = i;
    ip[i] = pos;
  }
  g.perm = perm.to(type.device());
  g.inv_perm = inv.to(type.device());
  return g;
}

HGTGraph HGTGraph::make(const torch::Tensor& node_type, const torch::Tensor& edge_index,
                        const torch::Tensor& edge_type, int64_t num_node_types,
                        int64_t num_edge_types) {
  require_index_vector(node_type, "HGT: node_type");
  require_index_vector(edge_type, "HGT: edge_type");
  require(edge_index.defined() && edge_index.dim() == 2 && edge_index.size(0) == 2 &&
              edge_index.scalar_type() == torch::kInt64,
          "HGT: edge_index must be a [2, E] int64 tensor");
  require(edge_index.size(1) == edge_type.size(0),
          "HGT: edge_index has " + std::to_string(edge_index.size(1)) + " edges, edge_type " +
              std::to_string(edge_type.size(0)));
  HGTGraph g;
  g.num_nodes = node_type.size(0);
  if (edge_index.size(1) > 0) {
    const int64_t lo = edge_index.min().item<int64_t>(), hi = edge_index.max().item<int64_t>();
    require(lo >= 0 && hi < g.num_nodes, "HGT: edge_index refers to node " +
                                             std::to_string(lo < 0 ? lo : hi) + " of " +
                                             std::to_string(g.num_nodes));
  }
  g.node_type = node_type;
  g.node_groups = TypeGroups::make(node_type, num_node_types);
  g.edge_groups = TypeGroups::make(edge_type, num_edge_types);
  // Edges are kept ordered by type: per-edge-type matrices then apply to
  // contiguous blocks, and the scatter reductions do not care about order.
  const torch::Tensor& perm = g.edge_groups.perm;
  g.src = edge_index[0].index_select(0, perm);
  g.dst = edge_index[1].index_select(0, perm);
  const torch::Tensor et = edge_type.index_select(0, perm);
  g.prior_index = (node_type.index_select(0, g.src) * num_edge_types + et) * num_node_types +
                  node_type.index_select(0, g.dst);
  return g;
}

EdgeSet add_reverse_edges(const torch::Tensor& edge_index, const torch::Tensor& edge_type,
                          int64_t num_edge_types) {
  require(edge_index.dim() == 2 && edge_index.size(0) == 2,
          "add_reverse_edges: edge_index must be [2, E]");
  require(edge_type.dim() == 1 && edge_type.size(0) == edge_index.size(1),
          "add_reverse_edges: edge_type must be [E]");
  EdgeSet out;
  out.edge_index = torch::cat({edge_index, edge_index.flip({0})}, 1);
  out.edge_type = torch::cat({edge_type, edge_type + num_edge_types}, 0);
  return out;
}

TypedLinearImpl::TypedLinearImpl(int64_t in_dim, int64_t out_dim, int64_t num_types) {
  require(in_dim >= 1 && out_dim >= 1 && num_types >= 1, "TypedLinear: sizes must be >= 1");
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_dim));
  weight = register_parameter("weight", uniform_param({num_types, in_dim, out_dim}, bound));
  bias = register_parameter("bias", uniform_param({num_types, out_dim}, bound));
}

torch::Tensor TypedLinearImpl::forward(const torch::Tensor& x, const TypeGroups& groups) {
  require(x.dim() == 2 && x.size(1) == weight.size(1),
          "TypedLinear: expected [N, " + std::to_string(weight.size(1)) + "] input");
  require(static_cast<int64_t>(groups.counts.size()) == weight.size(0) &&
              x.size(0) == groups.perm.size(0),
          "TypedLinear: type groups do not match the input");
  const std::vector<torch::Tensor> parts =
      x.index_select(0, groups.perm).split_with_sizes(groups.counts, 0);
  std::vector<torch::Tensor> outs;
  outs.reserve(parts.size());
  for (size_t t = 0; t < parts.size(); ++t) {
    const auto ti = static_cast<int64_t>(t);
    outs.push_back(torch::addmm(bias[ti], parts[t], weight[ti]));
  }
  return torch::cat(outs, 0).index_select(0, groups.inv_perm);
}

HGTConvImpl::HGTConvImpl(int64_t in_dim, int64_t out_dim, int64_t num_node_types,
                         int64_t num_edge_types, int64_t heads)
    : in_dim_(in_dim),
      out_dim_(out_dim),
      num_node_types_(num_node_types),
      num_edge_types_(num_edge_types),
      heads_(heads),
      d_k_(heads > 0 ? out_dim / heads : 0) {
  require(in_dim >= 1 && out_dim >= 1 && num_node_types >= 1 && num_edge_types >= 1 && heads >= 1,
          "HGTConv: sizes must be >= 1");
  require(out_dim % heads == 0, "HGTConv: out_dim " + std::to_string(out_dim) +
                                    " not divisible by heads " + std::to_string(heads));
  kqv_ = register_module("kqv", TypedLinear(in_dim, 3 * out_dim, num_node_types));
  out_ = register_module("out", TypedLinear(out_dim, out_dim, num_node_types));
  // Glorot bound for a d_k x d_k matrix: keeps the scale of k and v.
  const double rel_bound = std::sqrt(3.0 / static_cast<double>(d_k_));
  w_att =
      register_parameter("w_att", uniform_param({num_edge_types, heads, d_k_, d_k_}, rel_bound));
  w_msg =
      register_parameter("w_msg", uniform_param({num_edge_types, heads, d_k_, d_k_}, rel_bound));
  prior = register_parameter("prior",
                             torch::ones({num_node_types, num_edge_types, num_node_types, heads}));
  // sigmoid(1) ~ 0.73: mostly the new message, some of the input (as the
  // reference implementation initialises it).
  skip = register_parameter("skip", torch::ones({num_node_types}));
  if (in_dim != out_dim)
    res_proj_ = register_module(
        "res_proj", torch::nn::Linear(torch::nn::LinearOptions(in_dim, out_dim).bias(false)));
}

torch::Tensor HGTConvImpl::forward(const torch::Tensor& x, const torch::Tensor& node_type,
                                   const torch::Tensor& edge_index,
                                   const torch::Tensor& edge_type) {
  return forward(
      x, HGTGraph::make(node_type, edge_index, edge_type, num_node_types_, num_edge_types_));
}

torch::Tensor HGTConvImpl::forward(const torch::Tensor& x, const HGTGraph& g) {
  require(x.dim() == 2 && x.size(0) == g.num_nodes && x.size(1) == in_dim_,
          "HGTConv: expected x of [" + std::to_string(g.num_nodes) + ", " +
              std::to_string(in_dim_) + "]");
  require(static_cast<int64_t>(g.node_groups.counts.size()) == num_node_types_ &&
              static_cast<int64_t>(g.edge_groups.counts.size()) == num_edge_types_,
          "HGTConv: graph built for other type counts");
  const int64_t n = g.num_nodes, e = g.src.size(0);
  const torch::Tensor kqv = kqv_(x, g.node_groups).view({n, 3, heads_, d_k_});
  const torch::Tensor k = kqv.select(1, 0), q = kqv.select(1, 1), v = kqv.select(1, 2);

  const torch::Tensor k_e = per_edge_type(k.index_select(0, g.src), w_att, g.edge_groups.counts);
  const torch::Tensor v_e = per_edge_type(v.index_select(0, g.src), w_msg, g.edge_groups.counts);
  const torch::Tensor q_e = q.index_select(0, g.dst);
  const torch::Tensor mu = prior.view({-1, heads_}).index_select(0, g.prior_index);  // [E, H]
  const torch::Tensor score =
      (k_e * q_e).sum(-1) * mu / std::sqrt(static_cast<double>(d_k_));  // [E, H]
  // One softmax per target and head across all incoming edge types.
  const torch::Tensor attn = scatter_softmax(score, g.dst, n);
  const torch::Tensor msg = (v_e * attn.unsqueeze(-1)).reshape({e, out_dim_});
  const torch::Tensor agg = scatter_sum(msg, g.dst, n);  // 0 for nodes without in-edges

  // GELU on the aggregate before A-Linear, as in the reference implementation
  // of the paper (its sigma); smooth, so the finite-difference check is clean.
  const torch::Tensor h = out_(torch::gelu(agg), g.node_groups);
  const torch::Tensor gate = torch::sigmoid(skip).index_select(0, g.node_type).unsqueeze(1);
  const torch::Tensor res = res_proj_ ? res_proj_(x) : x;
  return gate * h + (1 - gate) * res;
}

HGTEncoderImpl::HGTEncoderImpl(int64_t in_dim, int64_t hidden, int64_t num_layers,
                               int64_t num_node_types, int64_t num_edge_types, int64_t heads) {
  require(num_layers >= 1, "HGTEncoder: num_layers must be >= 1");
  for (int64_t i = 0; i < num_layers; ++i)
    layers_.push_back(register_module(
        "conv" + std::to_string(i),
        HGTConv(i == 0 ? in_dim : hidden, hidden, num_node_types, num_edge_types, heads)));
}

torch::Tensor HGTEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& node_type,
                                      const torch::Tensor& edge_index,
                                      const torch::Tensor& edge_type) {
  const HGTConv& first = layers_.front();
  return forward(x, HGTGraph::make(node_type, edge_index, edge_type, first->num_node_types(),
                                   first->num_edge_types()));
}

torch::Tensor HGTEncoderImpl::forward(const torch::Tensor& x, const HGTGraph& g) {
  torch::Tensor h = x;
  for (size_t i = 0; i < layers_.size(); ++i) {
    h = layers_[i]->forward(h, g);
    // ReLU between layers only: the last layer's output keeps its sign for
    // the pooling and heads that follow.
    if (i + 1 < layers_.size()) h = torch::relu(h);
  }
  return h;
}

NodeEmbeddingImpl::NodeEmbeddingImpl(int64_t vocab_size, int64_t dim, int64_t num_node_types)
    : vocab_size_(vocab_size), num_node_types_(num_node_types) {
  require(vocab_size >= 1 && dim >= 1 && num_node_types >= 1, "NodeEmbedding: sizes must be >= 1");
  category_ = register_module("category", torch::nn::Embedding(vocab_size, dim));
  type_ = register_module("type", torch::nn::Embedding(num_node_types, dim));
  features_ = register_module("features", torch::nn::Linear(kNodeFeatureDim, dim));
}

torch::Tensor NodeEmbeddingImpl::forward(const torch::Tensor& category,
                                         const torch::Tensor& node_type,
                                         const torch::Tensor& features) {
  require_index_vector(category, "NodeEmbedding: category");
  require_index_vector(node_type, "NodeEmbedding: node_type");
  const int64_t n = category.size(0);
  require(node_type.size(0) == n && features.dim() == 2 && features.size(0) == n &&
              features.size(1) == kNodeFeatureDim,
          "NodeEmbedding: expected category [N], node_type [N], features [N, " +
              std::to_string(kNodeFeatureDim) + "]");
  if (n > 0) {
    const int64_t lo = category.min().item<int64_t>(), hi = category.max().item<int64_t>();
    require(lo >= 0 && hi < vocab_size_,
            "NodeEmbedding: category " + std::to_string(lo < 0 ? lo : hi) +
                " outside vocabulary of " + std::to_string(vocab_size_));
  }
  return category_(category) + type_(node_type) + features_(features);
}

}  // namespace relnav
