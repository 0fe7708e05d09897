// A checkpoint (.wnet, docs/checkpoint-format.md) as a model other programs run:
//   - ONNX (export/onnx_writer.h): input "obs" [batch, obs_dim] float32, the observation exactly
//     as the environment writes it (worker/observation.h: every value is already scaled to
//     [-1, 1] there, so the network's input needs no further normalisation and the checkpoint
//     holds none); outputs "q_values" [batch, A] (Q networks) or "logits" [batch, A] and "value"
//     [batch] (actor-critics), and "action" [batch] int64, the greedy action (ArgMax, ties to the
//     lowest index as in Wingman).
//   - PyTorch: a Python file defining the module (torch.nn.Linear layers) with a load() that
//     reads the weights from the .bin file beside it (float32 little-endian, state-dict order).
// Feed-forward networks only: Q (q and dueling heads) and actor-critic (shared or separate
// towers); a recurrent (LSTM) actor-critic is rejected with std::invalid_argument.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "learner/nn/checkpoint.h"

namespace wingman::exporter {

// One linear layer y = W x + b: W row-major [out, in] (torch.nn.Linear's layout), b [out].
struct Dense {
  int in = 0, out = 0;
  std::vector<float> w, b;
};

// A feed-forward network as layers, read from a checkpoint's flat parameters.
struct ExportedNet {
  enum Kind { kQ, kDueling, kActorCritic } kind = kQ;
  std::string architecture;
  int obs_dim = 0, num_actions = 0;
  std::string activation;            // "relu" | "tanh"
  std::vector<Dense> trunk, trunk2;  // hidden layers (trunk2: the value tower of separate nets)
  Dense head, head2;                 // output layer (head2: the value head of separate nets)
  bool separate = false;
};

// Throws learner::nn::CheckpointError for a bad file, std::invalid_argument for a recurrent or
// unknown architecture.
ExportedNet ReadExportedNet(const learner::nn::Checkpoint& checkpoint);

// The ONNX ModelProto bytes (onnx_writer.h: IR 7, opset 13).
std::string EncodeOnnx(const ExportedNet& net, const std::string& source);

// The PyTorch module file's text (loads `weights_file`, given relative to the .py file) and the
// weights' bytes.
std::string TorchModuleSource(const ExportedNet& net, const std::string& source,
                              const std::string& weights_file);
std::string TorchWeights(const ExportedNet& net);

}  // namespace wingman::exporter
