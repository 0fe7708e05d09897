#include "export/onnx_writer.h"

#include <cstring>

namespace wingman::exporter {
namespace {

// Field numbers of onnx.proto (IR version 7).
namespace model {
enum {
  kIrVersion = 1,
  kProducerName = 2,
  kProducerVersion = 3,
  kDocString = 6,
  kGraph = 7,
  kOpsetImport = 8,
  kMetadataProps = 14
};
}
namespace graph {
enum { kNode = 1, kName = 2, kInitializer = 5, kDocString = 10, kInput = 11, kOutput = 12 };
}
namespace node {
enum { kInput = 1, kOutput = 2, kName = 3, kOpType = 4, kAttribute = 5 };
}
namespace attr {
enum { kName = 1, kF = 2, kI = 3, kInts = 8, kType = 20 };
}
namespace tensor {
enum { kDims = 1, kDataType = 2, kName = 8, kRawData = 9 };
}
namespace value {
enum { kName = 1, kType = 2, kDocString = 3 };
}
enum {
  kTypeTensor = 1,
  kTensorElemType = 1,
  kTensorShape = 2,
  kShapeDim = 1,
  kDimValue = 1,
  kDimParam = 2
};
enum { kOpsetDomain = 1, kOpsetVersion = 2 };
enum { kEntryKey = 1, kEntryValue = 2 };
enum { kFloatType = 1, kInt64Type = 7 };

ProtoWriter Attribute(const OnnxAttribute& a) {
  ProtoWriter w;
  w.Bytes(attr::kName, a.name);
  switch (a.type) {
    case OnnxAttribute::kFloat:
      w.Float(attr::kF, a.f);
      break;
    case OnnxAttribute::kInt:
      w.Varint(attr::kI, static_cast<uint64_t>(a.i));
      break;
    case OnnxAttribute::kInts:
      for (int64_t v : a.ints) w.Varint(attr::kInts, static_cast<uint64_t>(v));
      break;
  }
  w.Varint(attr::kType, a.type);
  return w;
}

ProtoWriter Node(const OnnxNode& n) {
  ProtoWriter w;
  for (const auto& i : n.inputs) w.Bytes(node::kInput, i);
  for (const auto& o : n.outputs) w.Bytes(node::kOutput, o);
  if (!n.name.empty()) w.Bytes(node::kName, n.name);
  w.Bytes(node::kOpType, n.op_type);
  for (const auto& a : n.attributes) w.Message(node::kAttribute, Attribute(a));
  return w;
}

ProtoWriter Tensor(const OnnxTensor& t) {
  ProtoWriter w;
  for (int64_t d : t.dims) w.Varint(tensor::kDims, static_cast<uint64_t>(d));
  const bool f = !t.floats.empty();
  w.Varint(tensor::kDataType, f ? kFloatType : kInt64Type);
  w.Bytes(tensor::kName, t.name);
  // raw_data: little-endian values (this build's byte order on x86-64 and AArch64).
  std::string raw(f ? t.floats.size() * 4 : t.ints.size() * 8, '\0');
  if (f)
    std::memcpy(raw.data(), t.floats.data(), raw.size());
  else
    std::memcpy(raw.data(), t.ints.data(), raw.size());
  w.Bytes(tensor::kRawData, raw);
  return w;
}

ProtoWriter Value(const OnnxValue& v) {
  ProtoWriter shape;
  for (int64_t d : v.shape) {
    ProtoWriter dim;
    if (d < 0)
      dim.Bytes(kDimParam, "batch");
    else
      dim.Varint(kDimValue, static_cast<uint64_t>(d));
    shape.Message(kShapeDim, dim);
  }
  ProtoWriter tensor_type;
  tensor_type.Varint(kTensorElemType, v.elem_type);
  tensor_type.Message(kTensorShape, shape);
  ProtoWriter type;
  type.Message(kTypeTensor, tensor_type);
  ProtoWriter w;
  w.Bytes(value::kName, v.name);
  w.Message(value::kType, type);
  if (!v.doc.empty()) w.Bytes(value::kDocString, v.doc);
  return w;
}

}  // namespace

void ProtoWriter::RawVarint(uint64_t v) {
  while (v >= 0x80) {
    bytes_.push_back(static_cast<char>((v & 0x7f) | 0x80));
    v >>= 7;
  }
  bytes_.push_back(static_cast<char>(v));
}

void ProtoWriter::Varint(int field, uint64_t value) {
  RawVarint(static_cast<uint64_t>(field) << 3 | 0);
  RawVarint(value);
}

void ProtoWriter::Float(int field, float value) {
  RawVarint(static_cast<uint64_t>(field) << 3 | 5);
  char b[4];
  std::memcpy(b, &value, 4);
  bytes_.append(b, 4);
}

void ProtoWriter::Bytes(int field, const std::string& bytes) {
  RawVarint(static_cast<uint64_t>(field) << 3 | 2);
  RawVarint(bytes.size());
  bytes_.append(bytes);
}

std::string EncodeOnnxModel(const OnnxGraph& g, const std::string& producer_version) {
  ProtoWriter graph_w;
  for (const auto& n : g.nodes) graph_w.Message(graph::kNode, Node(n));
  graph_w.Bytes(graph::kName, g.name);
  for (const auto& t : g.initializers) graph_w.Message(graph::kInitializer, Tensor(t));
  if (!g.doc.empty()) graph_w.Bytes(graph::kDocString, g.doc);
  for (const auto& v : g.inputs) graph_w.Message(graph::kInput, Value(v));
  for (const auto& v : g.outputs) graph_w.Message(graph::kOutput, Value(v));

  ProtoWriter opset;
  opset.Bytes(kOpsetDomain, "");
  opset.Varint(kOpsetVersion, kOnnxOpset);
  ProtoWriter m;
  m.Varint(model::kIrVersion, kOnnxIrVersion);
  m.Bytes(model::kProducerName, "wingman");
  m.Bytes(model::kProducerVersion, producer_version);
  if (!g.doc.empty()) m.Bytes(model::kDocString, g.doc);
  m.Message(model::kGraph, graph_w);
  m.Message(model::kOpsetImport, opset);
  for (const auto& [k, v] : g.metadata) {
    ProtoWriter e;
    e.Bytes(kEntryKey, k);
    e.Bytes(kEntryValue, v);
    m.Message(model::kMetadataProps, e);
  }
  return m.bytes();
}

}  // namespace wingman::exporter
