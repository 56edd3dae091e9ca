// The training log a resume reads back (apps/train_log.hpp): the rows up to the resumed step are
// kept, the file rewritten, and their values handed to the loss curves.
#include <cmath>
#include <stdexcept>

#include "apps/train_log.hpp"
#include "tests/fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::ScratchFile scratch("train_log.csv");
  const std::string& path = scratch.write(fuzz::text(data, size));
  try {
    // train's header (apps/train_command.cpp), so that its real logs are seeds
    const app::TrainLog log(
        path, "step,epoch,lr,train_reconstruction,train_mmd,val_reconstruction,val_mmd,grad_norm,seconds", 5);
    for (const char* column : {"step", "lr", "val_mmd", "seconds"})
      for (double x : log.kept_column(column)) fuzz::require(!std::isinf(x), "a kept value is infinite");
    fuzz::require(log.kept_column("step").size() <= 5, "rows beyond the resumed step were kept");
  } catch (const std::exception& e) {
    fuzz::refused(e, path);
  }
  return 0;
}
