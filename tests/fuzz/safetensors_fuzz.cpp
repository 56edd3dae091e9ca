// safetensors files (nn/safetensors.hpp): the length field, the JSON header (entries, dtypes,
// shapes, offsets, metadata), and the values of every tensor it accepts.
#include <stdexcept>

#include "nn/safetensors.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::ScratchFile scratch("model.safetensors");
  const std::string& path = scratch.write(fuzz::text(data, size));
  try {
    const nn::SafetensorsFile file = nn::read_safetensors(path);
    for (const nn::TensorInfo& t : file.tensors()) {
      std::size_t product = 1;
      for (std::int64_t d : t.shape) product *= std::size_t(d);
      fuzz::require(t.count() == product, "a tensor's bytes do not hold its shape's values");
      fuzz::require(file.values(t.name).size() == product, "a tensor's values are not its shape's");
      file.finite_as(t.name, nn::DType::F32);
      std::vector<float> as_float(product);
      file.copy_values(t.name, as_float.data(), product);
    }
  } catch (const std::exception& e) {
    fuzz::refused(e, path);
  }
  return 0;
}
