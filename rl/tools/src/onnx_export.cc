// ONNX export with Debian's libonnx (protobuf messages of onnx-ml.proto, ONNX_NAMESPACE onnx)
// and its C++ checker. Weights go into initializers as float_data in row-major out x in
// order, which Gemm with transB = 1 reads as B[out, in]; Mlp keeps them column-major.
#include "rl/onnx_export.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "common/fields.h"
#include "rl/runner.h"

namespace rl {
namespace {

// An initializer of shape `dims` from a row-major out x in matrix or a vector.
void AddInitializer(onnx::GraphProto& graph, const std::string& name, const MatF& values,
                    bool is_vector) {
  onnx::TensorProto* t = graph.add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  if (is_vector) {
    t->add_dims(values.size());
  } else {
    t->add_dims(values.rows());
    t->add_dims(values.cols());
  }
  t->mutable_float_data()->Reserve(static_cast<int>(values.size()));
  for (Eigen::Index r = 0; r < values.rows(); ++r)
    for (Eigen::Index c = 0; c < values.cols(); ++c) t->add_float_data(values(r, c));
}

// A float tensor type [batch, width] with a symbolic batch dimension.
void SetBatchType(onnx::ValueInfoProto& value, const std::string& name, int width) {
  value.set_name(name);
  onnx::TypeProto_Tensor* tensor = value.mutable_type()->mutable_tensor_type();
  tensor->set_elem_type(onnx::TensorProto::FLOAT);
  onnx::TensorShapeProto* shape = tensor->mutable_shape();
  shape->add_dim()->set_dim_param("batch");
  shape->add_dim()->set_dim_value(width);
}

void AddMetadata(onnx::ModelProto& model, const std::string& key, const std::string& value) {
  onnx::StringStringEntryProto* entry = model.add_metadata_props();
  entry->set_key(key);
  entry->set_value(value);
}

// one layer's Gemm (input x, initializers prefix.weight and .bias) and, unless it is the
// last, its ELU; returns the layer's output name ("actions" for the last)
std::string AddLayerNodes(onnx::GraphProto& graph, const std::string& prefix, std::string x,
                          bool last) {
  onnx::NodeProto* gemm = graph.add_node();
  gemm->set_op_type("Gemm");
  gemm->set_name(prefix + ".gemm");
  gemm->add_input(x);
  gemm->add_input(prefix + ".weight");
  gemm->add_input(prefix + ".bias");
  x = last ? "actions" : prefix + ".linear";
  gemm->add_output(x);
  onnx::AttributeProto* trans_b = gemm->add_attribute();
  trans_b->set_name("transB");
  trans_b->set_type(onnx::AttributeProto::INT);
  trans_b->set_i(1);
  if (last) return x;

  onnx::NodeProto* elu = graph.add_node();
  elu->set_op_type("Elu");
  elu->set_name(prefix + ".elu");
  elu->add_input(x);
  x = prefix + ".elu";
  elu->add_output(x);
  onnx::AttributeProto* alpha = elu->add_attribute();
  alpha->set_name("alpha");
  alpha->set_type(onnx::AttributeProto::FLOAT);
  alpha->set_f(1.0f);
  return x;
}

}  // namespace

void ExportOnnx(const Policy& policy, const std::string& path) {
  GOOGLE_PROTOBUF_VERIFY_VERSION;
  const Mlp& actor = policy.actor;
  const Normalizer& norm = policy.normalizer;
  if (actor.num_layers() < 1 || norm.size() != actor.num_inputs())
    throw std::invalid_argument("ExportOnnx: the normalizer does not match the actor's inputs");

  onnx::ModelProto model;
  model.set_ir_version(onnx::IR_VERSION);
  model.set_producer_name("LineRides-CPU");
  model.set_doc_string(
      "UMV policy actor: raw observations to action means; the observation "
      "normalizer is folded into the first Gemm");
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  AddMetadata(model, "stunt", policy.stunt);
  AddMetadata(model, "stunt_file", policy.stunt_file);
  AddMetadata(model, "iterations", std::to_string(policy.iterations));
  AddMetadata(model, "env_steps", std::to_string(policy.env_steps));
  // how its actions map to targets in driving mode: "true" adds the command (the boing at
  // its posture command, the rear wheel at the speed command) to scale * action
  AddMetadata(model, "command_feedforward",
              PolicyTask(policy, path).actions.command_feedforward ? "true" : "false");

  onnx::GraphProto* graph = model.mutable_graph();
  graph->set_name("umv_policy");
  SetBatchType(*graph->add_input(), "obs", actor.num_inputs());
  SetBatchType(*graph->add_output(), "actions", actor.num_outputs());

  std::string x = "obs";
  for (int l = 0; l < actor.num_layers(); ++l) {
    const std::string prefix = "layer" + std::to_string(l);
    Eigen::MatrixXd w = actor.weight(l).cast<double>();
    Eigen::VectorXd b = actor.bias(l).cast<double>();
    if (l == 0) {
      // fold (x - mean) / s: W' = W diag(1/s), b' = b - W' mean
      const Eigen::VectorXd inv_s = (norm.var().array() + Normalizer::kEps).rsqrt();
      w = w * inv_s.asDiagonal();
      b -= w * norm.mean();
    }
    AddInitializer(*graph, prefix + ".weight", w.cast<float>(), false);
    AddInitializer(*graph, prefix + ".bias", b.cast<float>(), true);

    const bool last = l + 1 == actor.num_layers();
    x = AddLayerNodes(*graph, prefix, x, last);
  }

  // the official checker, before anything is written
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": the exported model fails the ONNX checker: " + e.what());
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes))
    throw std::runtime_error(path + ": cannot serialize the ONNX model");
  common::WriteFileAtomic(path, bytes);
}

}  // namespace rl
