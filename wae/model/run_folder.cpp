#include "wae/model/run_folder.hpp"

#include <filesystem>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "nn/checkpoint.hpp"

namespace wae {

namespace fs = std::filesystem;

Patience::Patience(BestValidation best, long patience, long every) : best_(best), patience_(patience), every_(every) {
  if (patience < 0 || every < 1)
    throw std::invalid_argument(
        fmt::format("Patience: {} validations every {} steps: need ≥ 0 and ≥ 1", patience, every));
}

bool Patience::improves(double value, long step) {
  if (!(value < best_.value)) return false;  // NaN (no validation) never improves
  best_ = {value, step};
  return true;
}

bool Patience::exhausted(long step) const { return patience_ > 0 && step - best_.step >= patience_ * every_; }

RunFolder::RunFolder(std::string folder) : folder_(std::move(folder)) {}

std::string RunFolder::path(const char* name) const { return (fs::path(folder_) / name).string(); }
std::string RunFolder::last() const { return path("last.safetensors"); }
std::string RunFolder::previous() const { return path("previous.safetensors"); }
std::string RunFolder::best() const { return path("best.safetensors"); }
std::string RunFolder::diverged() const { return path("diverged.safetensors"); }
std::string RunFolder::final_checkpoint() const { return path("final.safetensors"); }

void keep_as(const std::string& file, const std::string& as) {
  // Already so (a run killed between the link and the new checkpoint): rename() of two names of
  // one file does nothing and would leave the link behind.
  if (fs::exists(as) && fs::equivalent(file, as)) return;
  // Under a name of AtomicFile's pattern, so that one left by a killed run is removed as its
  // temporary files are.
  const std::string link = as + ".linked.tmp";
  fs::remove(link);
  std::error_code no_links;
  fs::create_hard_link(file, link, no_links);
  if (no_links) fs::copy_file(file, link);
  fs::rename(link, as);
}

void RunFolder::save_last(const Trainer& trainer) const {
  if (fs::exists(last())) keep_as(last(), previous());
  trainer.save(last());
}

void RunFolder::save_best(const Trainer& trainer, double val_reconstruction) const {
  trainer.save(best(), {{"val_reconstruction", fmt::format("{:.17g}", val_reconstruction)}});
}

void RunFolder::save_final(const Trainer& trainer) const {
  trainer.save(final_checkpoint());
  fs::remove(previous());
}

std::string RunFolder::recover(long step_count) const {
  // Good: some step ran on its weights and gave finite losses.
  const auto good = [&](const std::string& file) {
    return fs::exists(file) && nn::checkpoint_step(nn::read_safetensors(file)) < step_count;
  };
  std::string failed;
  if (fs::exists(last()) && !good(last())) {
    fs::rename(last(), diverged());
    if (good(previous())) fs::rename(previous(), last());
    failed = fmt::format(" The weights that failed are in {}.", diverged());
  }
  if (!good(last())) return "No good checkpoint was written yet." + failed;
  return fmt::format("The last good checkpoint is {} (step {}).{}", last(),
                     nn::checkpoint_step(nn::read_safetensors(last())), failed);
}

BestValidation RunFolder::resumed_best(long step_count) const {
  BestValidation b{std::numeric_limits<double>::infinity(), step_count};
  if (!fs::exists(best())) return b;
  const nn::SafetensorsFile file = nn::read_safetensors(best());
  const auto meta = file.metadata();
  const auto it = meta.find("val_reconstruction");
  const long step = nn::checkpoint_step(file);
  if (it == meta.end() || step > step_count) return b;
  try {
    return {std::stod(it->second), step};
  } catch (const std::exception&) {
    throw std::runtime_error(fmt::format("{}: malformed metadata 'val_reconstruction' = '{}'", best(), it->second));
  }
}

}  // namespace wae
