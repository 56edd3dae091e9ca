#pragma once
// The safetensors file format (Hugging Face; PyTorch reads and writes it), for F32 and F64 tensors.
//
//   bytes [0, 8)        N, the header's length: an unsigned 64-bit little-endian integer
//   bytes [8, 8 + N)    the header, JSON, e.g.
//                         {"decoder.bias": {"dtype": "F32", "shape": [54], "data_offsets": [0, 216]},
//                          "decoder.weight": {"dtype": "F32", "shape": [54, 64], "data_offsets": [216, 14040]},
//                          "__metadata__": {"step": "1200"}}
//   bytes [8 + N, end)  the data: each tensor's values, row-major, little-endian, at its
//                       [begin, end) byte offsets counted from the start of the data
//
// The tensors' byte ranges tile the data exactly (no gap, no overlap); metadata values are strings.
// Names and shapes are PyTorch's state_dict ones (a bias has shape [out]), so a file moves between
// this project and torch unchanged.
//
//   nn::Tensor<float> W = ...;                                          // [54, 64]
//   nn::write_safetensors("m.safetensors", {{"decoder.weight", {54, 64}, W.data()}}, {{"step", "1200"}});
//   nn::SafetensorsFile f = nn::read_safetensors("m.safetensors");      // validated whole
//   std::vector<double> w = f.values("decoder.weight");                 // 3456 values, row-major
//
// Reading checks everything a damaged or foreign file can get wrong and throws
// std::runtime_error naming the file (and the tensor): it never reads past what the file holds.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace nn {

// The element types read and written; other safetensors dtypes (F16, BF16, I64, ...) are refused.
enum class DType { F32, F64 };

const char* dtype_name(DType dtype);  // "F32", "F64"
std::size_t dtype_size(DType dtype);  // bytes per value: 4, 8

// A shape as the error messages write it: {3, 4} → "[3, 4]", {} → "[]".
std::string shape_text(const std::vector<std::int64_t>& shape);

// A tensor to write, viewed where it lives: shape-product values, row-major, at `f32` or `f64`
// (whichever the constructor was given); they are stored in that same precision.
struct TensorView {
  TensorView(std::string name, std::vector<std::int64_t> shape, const float* values);
  TensorView(std::string name, std::vector<std::int64_t> shape, const double* values);

  std::string name;
  std::vector<std::int64_t> shape;
  DType dtype;
  const float* f32 = nullptr;
  const double* f64 = nullptr;
};

// One tensor of a file that was read: where its bytes are in the data section.
struct TensorInfo {
  std::string name;
  DType dtype = DType::F32;
  std::vector<std::int64_t> shape;
  std::size_t begin = 0;  // byte offsets in the data section, [begin, end)
  std::size_t end = 0;

  std::size_t count() const { return (end - begin) / dtype_size(dtype); }  // = the product of shape
};

// A file whose header was read and validated; the file stays open and each tensor's values are
// read (and converted) on request, so that loading needs no copy of the whole file in memory.
// It reads the file it opened even if another is renamed over its path meanwhile (an AtomicFile).
class SafetensorsFile {
 public:
  SafetensorsFile(SafetensorsFile&& other) noexcept;
  SafetensorsFile& operator=(SafetensorsFile&& other) noexcept;
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;
  ~SafetensorsFile();

  const std::string& path() const { return path_; }
  const std::vector<TensorInfo>& tensors() const { return tensors_; }  // in the order of their data
  const std::map<std::string, std::string>& metadata() const { return metadata_; }

  const TensorInfo* find(const std::string& name) const;  // nullptr when absent
  const TensorInfo& at(const std::string& name) const;    // throws, naming the file and the tensor

  // The values of tensor `name`, row-major, converted to the requested precision.
  std::vector<double> values(const std::string& name) const;
  // Writes exactly `count` values into `out`; throws when the tensor holds another number of
  // values, or (into float) a finite F64 value beyond float's range.
  void copy_values(const std::string& name, float* out, std::size_t count) const;
  void copy_values(const std::string& name, double* out, std::size_t count) const;
  // Whether every value of tensor `name` is finite once converted to `precision` (an F64 value
  // beyond float's range is not, as F32).
  bool finite_as(const std::string& name, DType precision) const;

 private:
  SafetensorsFile() = default;
  friend SafetensorsFile read_safetensors(const std::string& path);
  // Calls use(first, values, n) for consecutive runs of t's values (from index `first`), as double.
  template <typename F>
  void for_each_chunk(const TensorInfo& t, F use) const;
  void read_bytes(std::size_t offset, std::size_t size, unsigned char* out) const;

  std::string path_;
  int fd_ = -1;                 // the open file
  std::size_t data_start_ = 0;  // 8 + N
  std::vector<TensorInfo> tensors_;
  std::map<std::string, std::size_t> index_;  // name → position in tensors_
  std::map<std::string, std::string> metadata_;
};

// Reads and validates `path`: its length field, its JSON header (every entry, its dtype, shape and
// offsets; the metadata), and that the offsets tile the data exactly.
SafetensorsFile read_safetensors(const std::string& path);

// Writes `tensors` (data in the order given) and `metadata` to `path`, atomically (AtomicFile).
// Throws std::invalid_argument for an empty, duplicate or reserved ("__metadata__") name, a negative
// dimension, or missing values.
void write_safetensors(const std::string& path, const std::vector<TensorView>& tensors,
                       const std::map<std::string, std::string>& metadata = {});

}  // namespace nn
