// A minimal writer of ONNX models (onnx/onnx.proto, IR version 7, opset 13): the protobuf wire
// format encoded by hand for the few messages an exported policy needs (ModelProto, GraphProto,
// NodeProto, AttributeProto, TensorProto, ValueInfoProto), so the build needs no protobuf library.
//
// Wire format: each field is a key varint (field_number << 3 | wire_type) followed by a varint
// (wire type 0), 4 little-endian bytes (5), or a length varint and that many bytes (2: strings,
// bytes, nested messages). Repeated scalars are written unpacked (one key per value), which every
// proto2 and proto3 parser accepts.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace wingman::exporter {

// Appends protobuf fields to a byte string.
class ProtoWriter {
 public:
  void Varint(int field, uint64_t value);           // wire type 0 (int32, int64, enum)
  void Float(int field, float value);               // wire type 5
  void Bytes(int field, const std::string& bytes);  // wire type 2 (string, bytes)
  void Message(int field, const ProtoWriter& m) { Bytes(field, m.bytes()); }
  const std::string& bytes() const { return bytes_; }

 private:
  void RawVarint(uint64_t value);
  std::string bytes_;
};

// One attribute of a node: an int, a float, or a list of ints.
struct OnnxAttribute {
  std::string name;
  enum Type { kFloat = 1, kInt = 2, kInts = 7 } type = kInt;
  float f = 0;
  int64_t i = 0;
  std::vector<int64_t> ints;
};

struct OnnxNode {
  std::string op_type;  // e.g. "Gemm"
  std::vector<std::string> inputs, outputs;
  std::vector<OnnxAttribute> attributes;
  std::string name;
};

// A constant tensor: float32 or int64 values, row-major with `dims`.
struct OnnxTensor {
  std::string name;
  std::vector<int64_t> dims;
  std::vector<float> floats;  // data_type FLOAT when non-empty
  std::vector<int64_t> ints;  // else data_type INT64
};

// A graph input or output: a tensor of elem_type (1 float, 7 int64) and shape; a dimension < 0 is
// the symbolic "batch".
struct OnnxValue {
  std::string name;
  int elem_type = 1;
  std::vector<int64_t> shape;
  std::string doc;
};

struct OnnxGraph {
  std::string name;
  std::string doc;
  std::vector<OnnxNode> nodes;
  std::vector<OnnxTensor> initializers;
  std::vector<OnnxValue> inputs, outputs;
  std::vector<std::pair<std::string, std::string>> metadata;  // ModelProto.metadata_props
};

inline constexpr int64_t kOnnxIrVersion = 7;
inline constexpr int64_t kOnnxOpset = 13;

// The serialised ModelProto of `graph` (IR 7, default domain opset 13).
std::string EncodeOnnxModel(const OnnxGraph& graph, const std::string& producer_version);

}  // namespace wingman::exporter
