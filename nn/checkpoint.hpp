#pragma once
// Checkpoints: a model's parameters, and for training also its optimizer's state, the step count
// and the random generator, in one safetensors file (nn/safetensors.hpp).
//
//   nn::save_parameters("model.safetensors", model, {{"hidden", "1024"}});  // weights, torch's names
//   nn::load_parameters("model.safetensors", model);   // every parameter present, exact shapes
//
//   nn::save_checkpoint("run/last.safetensors", model, adam, rng, {{"epoch", "3"}});
//   ...                                                 // a new process, a fresh model and optimizer
//   nn::load_checkpoint("run/last.safetensors", model, adam, rng);  // training continues exactly
//
// What the file holds:
//   - each parameter under its state_dict name ("encoder.weight_ih_l0"), in torch's shape
//     (Parameter::shape: a bias is [out]), F32 for a float model, F64 for a double one;
//   - each optimizer tensor under "optimizer." + its own name ("optimizer.exp_avg.decoder.bias"),
//     in the shape of the parameter it follows;
//   - metadata "step" (the optimizer's step_count()) and "rng" (the std::mt19937_64's state as its
//     operator<< writes it), besides the caller's own strings.
//   - a companion trained beside the model but not part of it (a GAN's critic) may be saved with it
//     under "training." + its name, its optimizer's tensors then under "optimizer.…training.…".
// A checkpoint's weights load alone with load_parameters, which skips the "optimizer." and
// "training." tensors.
//
// The optimizer is any type with torch-like state: nn::Adam, nn::SGD, i.e.
//   std::vector<std::pair<std::string, Tensor<T>*>> state();  long step_count();  set_step_count(long).
//
// Loading is all-or-nothing: a first pass checks the whole file (every name, every shape, finite
// values) before the second reads the values into place, so a file that does not fit leaves model,
// optimizer and generator untouched. (Only a read error in the second pass, such as a file cut short
// in place while being read, could stop half-way; our own writes replace files by rename.)
// Errors throw std::runtime_error naming the file and the tensors at fault.

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "nn/parameter.hpp"
#include "nn/safetensors.hpp"

namespace nn {

// One tensor of a checkpoint: its name in the file, its torch shape and its tensor: the one it is
// read into (Stored = Tensor<T>), or, when saving from a const model, written from (const Tensor<T>).
template <typename T, typename Stored = Tensor<T>>
struct CheckpointEntry {
  std::string name;
  std::vector<std::int64_t> shape;
  Stored* tensor;
};

// ---- untyped helpers (checkpoint.cpp) ----

// Throws, listing every problem, unless the file holds exactly `expected` (name, shape) — apart from
// tensors whose names start with one of `skipped_prefixes`, which are ignored.
void check_checkpoint_tensors(const SafetensorsFile& file,
                              const std::vector<std::pair<std::string, std::vector<std::int64_t>>>& expected,
                              const std::vector<std::string>& skipped_prefixes);
// Throws std::invalid_argument unless the product of `shape` is `size` (a layer's bookkeeping error).
void check_parameter_shape(const std::string& name, const std::vector<std::int64_t>& shape, std::int64_t size);
// Throws std::invalid_argument when the caller's metadata uses a key the checkpoint reserves.
void check_user_metadata(const std::map<std::string, std::string>& metadata);
std::string rng_state_text(const std::mt19937_64& rng);
// The generator and step count stored in a checkpoint's metadata; throws naming the file when
// either is absent or malformed.
std::mt19937_64 checkpoint_rng(const SafetensorsFile& file);
long checkpoint_step(const SafetensorsFile& file);

// ---- the entries of a model and of an optimizer ----

// A module's parameters as entries: writable from a module, read-only from a const one.
template <typename T, typename ModuleRef>  // Module<T> or const Module<T>
auto parameter_entries(ModuleRef& model) {
  using Stored = std::remove_pointer_t<decltype(&model.parameters()[0].second->value)>;
  std::vector<CheckpointEntry<T, Stored>> entries;
  for (auto& [name, p] : model.parameters()) {
    check_parameter_shape(name, p->shape, p->value.size());
    entries.push_back({name, p->shape, &p->value});
  }
  return entries;
}

// An optimizer tensor named "<kind>.<parameter>" takes that parameter's torch shape; any other keeps
// its own [rows, cols].
template <typename T, typename Stored, typename Optimizer>  // Optimizer const when Stored is
std::vector<CheckpointEntry<T, Stored>> optimizer_entries(Optimizer& optimizer,
                                                          const std::vector<CheckpointEntry<T, Stored>>& params) {
  std::vector<CheckpointEntry<T, Stored>> entries;
  for (auto& [name, tensor] : optimizer.state()) {
    std::vector<std::int64_t> shape = {std::int64_t(tensor->rows()), std::int64_t(tensor->cols())};
    const auto dot = name.find('.');
    for (const CheckpointEntry<T, Stored>& p : params)
      if (dot != std::string::npos && name.compare(dot + 1, std::string::npos, p.name) == 0 &&
          p.tensor->rows() == tensor->rows() && p.tensor->cols() == tensor->cols())
        shape = p.shape;
    entries.push_back({"optimizer." + name, shape, tensor});
  }
  return entries;
}

template <typename T, typename Stored>
void write_checkpoint_entries(const std::string& path, const std::vector<CheckpointEntry<T, Stored>>& entries,
                              const std::map<std::string, std::string>& metadata) {
  std::vector<TensorView> views;
  for (const CheckpointEntry<T, Stored>& e : entries) views.emplace_back(e.name, e.shape, e.tensor->data());
  write_safetensors(path, views, metadata);
}

// Throws unless the file holds exactly `entries` (names, shapes) and their values are finite in T:
// the first pass of a load, which changes nothing.
template <typename T>
void check_checkpoint_entries(const SafetensorsFile& file, const std::vector<CheckpointEntry<T>>& entries,
                              const std::vector<std::string>& skipped_prefixes) {
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> expected;
  for (const CheckpointEntry<T>& e : entries) expected.emplace_back(e.name, e.shape);
  check_checkpoint_tensors(file, expected, skipped_prefixes);
  const DType precision = std::is_same_v<T, float> ? DType::F32 : DType::F64;
  for (const CheckpointEntry<T>& e : entries)
    if (!file.finite_as(e.name, precision))  // a diverged run's NaN would otherwise come back silently
      throw std::runtime_error(fmt::format("{}: tensor '{}' holds non-finite values (NaN or inf) as {}", file.path(),
                                           e.name, dtype_name(precision)));
}

// The second pass: the values read straight into the tensors (no second copy of the model in memory).
template <typename T>
void assign_checkpoint_entries(const SafetensorsFile& file, const std::vector<CheckpointEntry<T>>& entries) {
  for (const CheckpointEntry<T>& e : entries) file.copy_values(e.name, e.tensor->data(), std::size_t(e.tensor->size()));
}

// ---- the API ----

// The model's parameters, atomically, under their state_dict names.
template <typename T>
void save_parameters(const std::string& path, const Module<T>& model,
                     const std::map<std::string, std::string>& metadata = {}) {
  write_checkpoint_entries(path, parameter_entries<T>(model), metadata);
}

// Every parameter of `model` from `path`, which must hold each under its name in exactly its shape,
// and no other tensor besides "optimizer." and "training." ones. Returns the file's metadata.
template <typename T>
std::map<std::string, std::string> load_parameters(const std::string& path, Module<T>& model) {
  const SafetensorsFile file = read_safetensors(path);
  const std::vector<CheckpointEntry<T>> entries = parameter_entries<T>(model);
  check_checkpoint_entries(file, entries, {"optimizer.", "training."});
  assign_checkpoint_entries(file, entries);
  return file.metadata();
}

// Everything training needs to continue exactly: parameters, optimizer state and step count, and
// the generator's state. `metadata` may not use the keys "step" and "rng".
template <typename T, typename Optimizer>
void save_checkpoint(const std::string& path, const Module<T>& model, const Optimizer& optimizer,
                     const std::mt19937_64& rng, const std::map<std::string, std::string>& metadata = {}) {
  check_user_metadata(metadata);
  auto entries = parameter_entries<T>(model);
  const auto state = optimizer_entries(optimizer, entries);
  entries.insert(entries.end(), state.begin(), state.end());
  std::map<std::string, std::string> all = metadata;
  all["step"] = std::to_string(optimizer.step_count());
  all["rng"] = rng_state_text(rng);
  write_checkpoint_entries(path, entries, all);
}

// Restores what save_checkpoint wrote into a model and optimizer built as the saved ones were
// (same names, same shapes; the file may hold no other tensor). Returns the file's metadata.
template <typename T, typename Optimizer>
std::map<std::string, std::string> load_checkpoint(const std::string& path, Module<T>& model, Optimizer& optimizer,
                                                   std::mt19937_64& rng) {
  const SafetensorsFile file = read_safetensors(path);
  std::vector<CheckpointEntry<T>> entries = parameter_entries<T>(model);
  const std::vector<CheckpointEntry<T>> state = optimizer_entries(optimizer, entries);
  entries.insert(entries.end(), state.begin(), state.end());
  const long step = checkpoint_step(file);
  const std::mt19937_64 saved_rng = checkpoint_rng(file);
  check_checkpoint_entries(file, entries, {});
  assign_checkpoint_entries(file, entries);
  optimizer.set_step_count(step);
  rng = saved_rng;
  return file.metadata();
}

}  // namespace nn
