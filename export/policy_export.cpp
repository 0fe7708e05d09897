#include "export/policy_export.h"

#include <cstring>
#include <sstream>
#include <stdexcept>

#include "export/onnx_writer.h"
#include "learner/nn/actor_critic.h"
#include "learner/nn/layers.h"
#include "learner/nn/network.h"
#include "wingman/version.h"

namespace wingman::exporter {
namespace {

// Reads Linear(in, out) from the flat parameters at *p: W column-major [out, in], then b [out]
// (docs/checkpoint-format.md), into row-major W.
Dense TakeDense(const std::vector<float>& params, size_t* p, int in, int out) {
  Dense d{in, out, std::vector<float>(static_cast<size_t>(in) * out), std::vector<float>(out)};
  const float* w = params.data() + *p;
  for (int r = 0; r < out; ++r) {
    for (int c = 0; c < in; ++c)
      d.w[static_cast<size_t>(r) * in + c] = w[static_cast<size_t>(c) * out + r];
  }
  *p += static_cast<size_t>(in) * out;
  std::memcpy(d.b.data(), params.data() + *p, sizeof(float) * out);
  *p += out;
  return d;
}

std::vector<Dense> TakeTrunk(const std::vector<float>& params, size_t* p, int in,
                             const std::vector<int>& hidden) {
  std::vector<Dense> layers;
  for (int h : hidden) {
    layers.push_back(TakeDense(params, p, in, h));
    in = h;
  }
  return layers;
}

int Width(const std::vector<Dense>& trunk, int obs_dim) {
  return trunk.empty() ? obs_dim : trunk.back().out;
}

// ONNX nodes of a tower: Gemm (Y = X B + C with B = W^T [in, out]) and the activation per layer.
class GraphBuilder {
 public:
  explicit GraphBuilder(OnnxGraph* g) : g_(g) {}
  std::string Dense(const std::string& x, const exporter::Dense& d, const std::string& name) {
    OnnxTensor b{name + ".weight_t",
                 {d.in, d.out},
                 std::vector<float>(static_cast<size_t>(d.in) * d.out),
                 {}};
    for (int r = 0; r < d.out; ++r) {
      for (int c = 0; c < d.in; ++c)
        b.floats[static_cast<size_t>(c) * d.out + r] = d.w[static_cast<size_t>(r) * d.in + c];
    }
    OnnxTensor c{name + ".bias", {d.out}, d.b, {}};
    g_->initializers.push_back(std::move(b));
    g_->initializers.push_back(std::move(c));
    return Op("Gemm", {x, name + ".weight_t", name + ".bias"}, name);
  }
  std::string Op(const std::string& op, std::vector<std::string> inputs, const std::string& out,
                 std::vector<OnnxAttribute> attributes = {}) {
    g_->nodes.push_back({op, std::move(inputs), {out}, std::move(attributes), out});
    return out;
  }
  std::string Ints(const std::string& name, std::vector<int64_t> values) {
    g_->initializers.push_back(
        {name, {static_cast<int64_t>(values.size())}, {}, std::move(values)});
    return name;
  }
  // Columns [begin, end) of x [batch, n].
  std::string Columns(const std::string& x, int64_t begin, int64_t end, const std::string& out) {
    return Op(
        "Slice",
        {x, Ints(out + ".starts", {begin}), Ints(out + ".ends", {end}), Ints(out + ".axes", {1})},
        out);
  }
  std::string Tower(const std::string& x, const std::vector<exporter::Dense>& trunk,
                    const exporter::Dense& head, const std::string& activation,
                    const std::string& prefix) {
    std::string h = x;
    const std::string act = activation == "tanh" ? "Tanh" : "Relu";
    for (size_t i = 0; i < trunk.size(); ++i) {
      const std::string name = prefix + "trunk." + std::to_string(i);
      h = Op(act, {Dense(h, trunk[i], name)},
             name + "." + (activation == "tanh" ? "tanh" : "relu"));
    }
    return Dense(h, head, prefix + "head");
  }

 private:
  OnnxGraph* g_;
};

}  // namespace

ExportedNet ReadExportedNet(const learner::nn::Checkpoint& ckpt) {
  ExportedNet net;
  net.architecture = ckpt.architecture;
  size_t p = 0;
  if (ckpt.architecture.rfind("mlp-", 0) == 0) {
    const auto spec = learner::nn::NetworkSpec::Parse(ckpt.architecture);
    net.kind = spec.head == learner::nn::Head::kDueling ? ExportedNet::kDueling : ExportedNet::kQ;
    net.obs_dim = spec.obs_dim;
    net.num_actions = spec.num_actions;
    net.activation = learner::nn::ToString(spec.activation);
    net.trunk = TakeTrunk(ckpt.params, &p, spec.obs_dim, spec.hidden);
    const int outs = spec.num_actions + (net.kind == ExportedNet::kDueling ? 1 : 0);
    net.head = TakeDense(ckpt.params, &p, Width(net.trunk, spec.obs_dim), outs);
  } else if (ckpt.architecture.rfind("ac-", 0) == 0) {
    const auto spec = learner::nn::ActorCriticSpec::Parse(ckpt.architecture);
    if (spec.lstm > 0) {
      throw std::invalid_argument(
          "architecture '" + ckpt.architecture +
          "': recurrent (LSTM) actor-critics are not exported, feed-forward ones are");
    }
    net.kind = ExportedNet::kActorCritic;
    net.obs_dim = spec.obs_dim;
    net.num_actions = spec.num_actions;
    net.activation = learner::nn::ToString(spec.activation);
    net.separate = !spec.shared;
    // Tower by tower, policy first (learner/nn/actor_critic.h).
    net.trunk = TakeTrunk(ckpt.params, &p, spec.obs_dim, spec.hidden);
    net.head = TakeDense(ckpt.params, &p, Width(net.trunk, spec.obs_dim),
                         spec.shared ? spec.num_actions + 1 : spec.num_actions);
    if (net.separate) {
      net.trunk2 = TakeTrunk(ckpt.params, &p, spec.obs_dim, spec.hidden);
      net.head2 = TakeDense(ckpt.params, &p, Width(net.trunk2, spec.obs_dim), 1);
    }
  } else {
    throw std::invalid_argument("unknown network architecture '" + ckpt.architecture + "'");
  }
  if (p != ckpt.params.size()) {
    throw std::invalid_argument("architecture '" + ckpt.architecture + "' reads " +
                                std::to_string(p) + " parameters, the checkpoint has " +
                                std::to_string(ckpt.params.size()));
  }
  if (net.activation != "relu" && net.activation != "tanh") {
    throw std::invalid_argument("activation '" + net.activation +
                                "': only relu and tanh are exported");
  }
  return net;
}

std::string EncodeOnnx(const ExportedNet& net, const std::string& source) {
  OnnxGraph g;
  g.name = "wingman_policy";
  g.doc = "Wingman policy " + net.architecture + " from " + source +
          ". Input obs: the environment's observation as it writes it (already scaled to [-1, 1]).";
  g.inputs.push_back({"obs", 1, {-1, net.obs_dim}, "observation [batch, obs_dim]"});
  GraphBuilder b(&g);
  const int a = net.num_actions;
  const OnnxAttribute axis1{"axis", OnnxAttribute::kInt, 0, 1, {}};
  const OnnxAttribute nokeep{"keepdims", OnnxAttribute::kInt, 0, 0, {}};
  std::string scores;
  if (net.kind == ExportedNet::kActorCritic) {
    const std::string u =
        b.Tower("obs", net.trunk, net.head, net.activation, net.separate ? "policy." : "");
    std::string v;
    if (net.separate) {
      scores = b.Op("Identity", {u}, "logits");
      v = b.Tower("obs", net.trunk2, net.head2, net.activation, "value.");
    } else {
      scores = b.Columns(u, 0, a, "logits");
      v = b.Columns(u, a, a + 1, "value_column");
    }
    b.Op("Squeeze", {v, b.Ints("value.squeeze_axes", {1})}, "value");
    g.outputs.push_back({"logits", 1, {-1, a}, "policy logits [batch, actions]"});
    g.outputs.push_back({"value", 1, {-1}, "V(s) [batch]"});
  } else if (net.kind == ExportedNet::kDueling) {
    // eq. 4.3: Q = A + (V - mean_a A), in Wingman's order of operations (DuelingForward).
    const std::string u = b.Tower("obs", net.trunk, net.head, net.activation, "");
    const std::string v = b.Columns(u, 0, 1, "state_value");
    const std::string adv = b.Columns(u, 1, a + 1, "advantage");
    const std::string mean = b.Op(
        "ReduceMean", {adv}, "advantage_mean",
        {{"axes", OnnxAttribute::kInts, 0, 0, {1}}, {"keepdims", OnnxAttribute::kInt, 0, 1, {}}});
    const std::string shift = b.Op("Sub", {v, mean}, "shift");
    scores = b.Op("Add", {adv, shift}, "q_values");
    g.outputs.push_back({"q_values", 1, {-1, a}, "Q(s, .) [batch, actions]"});
  } else {
    const std::string u = b.Tower("obs", net.trunk, net.head, net.activation, "");
    scores = b.Op("Identity", {u}, "q_values");
    g.outputs.push_back({"q_values", 1, {-1, a}, "Q(s, .) [batch, actions]"});
  }
  b.Op("ArgMax", {scores}, "action", {axis1, nokeep});
  g.outputs.push_back({"action", 7, {-1}, "greedy action [batch] (ties: the lowest index)"});
  g.metadata = {{"architecture", net.architecture}, {"source", source}};
  return EncodeOnnxModel(g, kVersion);
}

namespace {

// (name, layer) pairs in state-dict order.
std::vector<std::pair<std::string, const Dense*>> StateLayers(const ExportedNet& net) {
  std::vector<std::pair<std::string, const Dense*>> out;
  const std::string p = net.separate ? "policy_" : "";
  for (size_t i = 0; i < net.trunk.size(); ++i)
    out.push_back({p + "trunk." + std::to_string(2 * i), &net.trunk[i]});
  out.push_back({p + "head", &net.head});
  if (net.separate) {
    for (size_t i = 0; i < net.trunk2.size(); ++i)
      out.push_back({"value_trunk." + std::to_string(2 * i), &net.trunk2[i]});
    out.push_back({"value_head", &net.head2});
  }
  return out;
}

std::string TrunkSource(const std::vector<Dense>& trunk, const std::string& act) {
  std::ostringstream s;
  s << "nn.Sequential(";
  for (size_t i = 0; i < trunk.size(); ++i) {
    s << (i ? ", " : "") << "nn.Linear(" << trunk[i].in << ", " << trunk[i].out << "), "
      << (act == "tanh" ? "nn.Tanh()" : "nn.ReLU()");
  }
  s << ")";
  return s.str();
}

}  // namespace

std::string TorchWeights(const ExportedNet& net) {
  std::string bytes;
  for (const auto& [name, d] : StateLayers(net)) {
    bytes.append(reinterpret_cast<const char*>(d->w.data()), d->w.size() * sizeof(float));
    bytes.append(reinterpret_cast<const char*>(d->b.data()), d->b.size() * sizeof(float));
  }
  return bytes;
}

std::string TorchModuleSource(const ExportedNet& net, const std::string& source,
                              const std::string& weights_file) {
  const bool ac = net.kind == ExportedNet::kActorCritic;
  std::ostringstream s;
  s << "\"\"\"Wingman policy " << net.architecture << " (from " << source
    << "), as a PyTorch module.\n\n"
    << "    import importlib.util, torch\n"
    << "    spec = importlib.util.spec_from_file_location(\"policy\", \"THIS_FILE.py\")\n"
    << "    policy = importlib.util.module_from_spec(spec); spec.loader.exec_module(policy)\n"
    << "    model = policy.load()          # weights from " << weights_file << " beside this file\n"
    << "    torch.save(model.state_dict(), \"policy.pt\")\n\n"
    << "forward(obs [batch, " << net.obs_dim
    << "] float32, the observation as the environment writes it) returns "
    << (ac ? "(logits [batch, A], value [batch])" : "Q(s, .) [batch, A]")
    << "; act(obs) the greedy action.\n"
    << "\"\"\"\n"
    << "import os\n\nimport numpy as np\nimport torch\nfrom torch import nn\n\n"
    << "ARCHITECTURE = \"" << net.architecture << "\"\n"
    << "OBS_DIM = " << net.obs_dim << "\nNUM_ACTIONS = " << net.num_actions << "\n"
    << "WEIGHTS = \"" << weights_file << "\"  # float32 little-endian, state-dict order\n\n\n"
    << "class WingmanPolicy(nn.Module):\n"
    << "    def __init__(self):\n        super().__init__()\n";
  const int a = net.num_actions;
  if (net.separate) {
    s << "        self.policy_trunk = " << TrunkSource(net.trunk, net.activation) << "\n"
      << "        self.policy_head = nn.Linear(" << net.head.in << ", " << net.head.out << ")\n"
      << "        self.value_trunk = " << TrunkSource(net.trunk2, net.activation) << "\n"
      << "        self.value_head = nn.Linear(" << net.head2.in << ", " << net.head2.out << ")\n\n"
      << "    def forward(self, obs):\n"
      << "        logits = self.policy_head(self.policy_trunk(obs))  # [B, A]\n"
      << "        value = self.value_head(self.value_trunk(obs))[:, 0]  # [B]\n"
      << "        return logits, value\n\n"
      << "    def act(self, obs):\n        return self.forward(obs)[0].argmax(dim=1)\n";
  } else {
    s << "        self.trunk = " << TrunkSource(net.trunk, net.activation) << "\n"
      << "        self.head = nn.Linear(" << net.head.in << ", " << net.head.out << ")\n\n"
      << "    def forward(self, obs):\n"
      << "        u = self.head(self.trunk(obs))  # [B, " << net.head.out << "]\n";
    if (ac) {
      s << "        return u[:, :" << a << "], u[:, " << a << "]  # logits [B, A], value [B]\n\n"
        << "    def act(self, obs):\n        return self.forward(obs)[0].argmax(dim=1)\n";
    } else if (net.kind == ExportedNet::kDueling) {
      s << "        v, adv = u[:, :1], u[:, 1:]  # V(s) [B, 1], A(s, .) [B, A]\n"
        << "        return adv + (v - adv.mean(dim=1, keepdim=True))  # eq. 4.3\n\n"
        << "    def act(self, obs):\n        return self.forward(obs).argmax(dim=1)\n";
    } else {
      s << "        return u  # Q(s, .) [B, A]\n\n"
        << "    def act(self, obs):\n        return self.forward(obs).argmax(dim=1)\n";
    }
  }
  s << "\n\ndef load(weights=None):\n"
    << "    \"\"\"The module with the exported weights (default: WEIGHTS beside this file).\"\"\"\n"
    << "    path = weights or os.path.join(os.path.dirname(os.path.abspath(__file__)), WEIGHTS)\n"
    << "    flat = np.fromfile(path, dtype=\"<f4\")\n"
    << "    model = WingmanPolicy()\n"
    << "    state, offset = {}, 0\n"
    << "    for name, tensor in model.state_dict().items():\n"
    << "        n = tensor.numel()\n"
    << "        if offset + n > flat.size:\n"
    << "            raise ValueError(f\"{path}: {flat.size} floats, {name} needs more\")\n"
    << "        state[name] = torch.from_numpy(flat[offset:offset + "
       "n].copy()).reshape(tensor.shape)\n"
    << "        offset += n\n"
    << "    if offset != flat.size:\n"
    << "        raise ValueError(f\"{path}: {flat.size} floats, the module has {offset}\")\n"
    << "    model.load_state_dict(state)\n"
    << "    return model.eval()\n";
  return s.str();
}

}  // namespace wingman::exporter
