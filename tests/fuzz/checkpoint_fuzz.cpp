// A model checkpoint as the commands load it (wae/model/trained_model.hpp): its configuration,
// actions and normalization (JSON in the safetensors metadata), its parameters, and the training
// state a resume reads (step count, generator).
#include <stdexcept>

#include "nn/checkpoint.hpp"
#include "tests/fuzz/fuzz_target.hpp"
#include "wae/model/trained_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::ScratchFile scratch("last.safetensors");
  const std::string& path = scratch.write(fuzz::text(data, size));
  try {
    const wae::TrainedModel m = wae::load_trained_model(path);
    fuzz::require(m.stats.dims() == m.config.dims, "a loaded model's normalization does not fit it");
  } catch (const std::exception& e) {
    fuzz::refused(e, path);
  }
  try {
    const nn::SafetensorsFile file = nn::read_safetensors(path);
    nn::checkpoint_step(file);
    nn::checkpoint_rng(file);
  } catch (const std::exception& e) {
    fuzz::refused(e, path);
  }
  return 0;
}
