#include "wae/evaluation/evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "wae/evaluation/c2st.hpp"
#include "wae/evaluation/clip_pca.hpp"
#include "wae/evaluation/euler_error.hpp"
#include "wae/evaluation/motion_metrics.hpp"
#include "wae/evaluation/nearest_clip.hpp"
#include "wae/evaluation/power_spectrum.hpp"
#include "wae/model/action_condition.hpp"
#include "wae/model/code_density.hpp"
#include "wae/model/mmd.hpp"
#include "wae/motion/skeleton.hpp"

namespace wae {

void Reconstruction::add(const Reconstruction& r) {
  clips += r.clips, model += r.model, mean_pose += r.mean_pose, nearest += r.nearest, still += r.still;
  pca += r.pca, pca_double += r.pca_double, euler += r.euler, euler_mean_pose += r.euler_mean_pose;
  model_mm += r.model_mm, mean_pose_mm += r.mean_pose_mm, still_mm += r.still_mm, pca_mm += r.pca_mm;
}

double position_error(const Frames& a, const Frames& b) {
  if (a.rows() != b.rows() || a.cols() != kFrameDims || b.cols() != kFrameDims)
    throw std::invalid_argument(fmt::format("position_error: clips [{}, {}] and [{}, {}], not [T, {}] both", a.rows(),
                                            a.cols(), b.rows(), b.cols(), kFrameDims));
  double sum = 0;
  for (Eigen::Index t = 0; t < a.rows(); ++t) {
    Eigen::RowVectorXd fa = a.row(t), fb = b.row(t);
    fa.head(3).setZero(), fb.head(3).setZero();
    sum += (forward_kinematics(fa) - forward_kinematics(fb)).rowwise().norm().sum();
  }
  return sum / double(a.rows() * kNumJoints);
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Clip features (clip_features) of n of the clips, evenly spread; empty when n is too few for a
// C2ST's folds, and every comparison of it is then NaN.
Eigen::MatrixXd features(const std::vector<Frames>& clips, size_t n) {
  if (n < size_t(C2stOptions{}.folds) || clips.empty()) return {};
  return feature_matrix(spread(clips, n));
}

double c2st(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, std::uint64_t seed) {
  C2stOptions o;
  o.seed = seed;
  return classifier_two_sample_test(a, b, o).accuracy;
}

Realism compare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, std::uint64_t seed) {
  Realism r;
  r.rows = std::min(a.rows(), b.rows());
  if (a.size() == 0 || b.size() == 0) return r;
  r.c2st = c2st(a, b, seed);
  r.frechet_parts = frechet_parts(a, b);
  r.frechet = r.frechet_parts.total();
  return r;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double e) { return !std::isfinite(e); }), v.end());
  if (v.empty()) return kNaN;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(mid), v.end());
  if (v.size() % 2 == 1) return v[mid];
  return 0.5 * (v[mid] + *std::max_element(v.begin(), v.begin() + long(mid)));
}

std::vector<FeatureGroup> by_feature_group(const Eigen::MatrixXd& generated, const Eigen::MatrixXd& real,
                                           std::uint64_t seed) {
  std::vector<FeatureGroup> groups = {
      {"pose (mean)"}, {"spread (std)"}, {"speed (mean |velocity|)"}, {"acceleration (mean |acceleration|)"}};
  if (generated.size() == 0 || real.size() == 0) return groups;
  const Eigen::Index D = generated.cols() / 4;
  for (Eigen::Index g = 0; g < 4; ++g) {
    const Eigen::MatrixXd ga = generated.middleCols(g * D, D), gb = real.middleCols(g * D, D);
    groups[size_t(g)].c2st = c2st(ga, gb, seed);
    if (g == 0) continue;  // the pose is not a magnitude
    const Eigen::ArrayXd ratio = ga.colwise().mean().array() / gb.colwise().mean().array();
    groups[size_t(g)].ratio = median(std::vector<double>(ratio.begin(), ratio.end()));
  }
  return groups;
}

double median_nearest(const std::vector<Frames>& clips, const std::vector<Sequence>& train, int stride) {
  std::vector<double> d;
  for (const NearestClip& c : nearest_clips(clips, train, stride)) d.push_back(c.error);
  return median(d);
}

// Everything a GeneratedSet holds but its memorization, which costs a nearest-clip search.
GeneratedSet describe(std::string name, const std::vector<Frames>& clips, const std::vector<std::string>& names,
                      const Eigen::MatrixXd& real_f, const Eigen::MatrixXd& training_f,
                      const Eigen::MatrixXd& real_spectrum, const Eigen::MatrixXd& training_spectrum, size_t n,
                      std::uint64_t seed) {
  GeneratedSet s;
  s.name = std::move(name);
  if (clips.empty()) return s;
  const Eigen::MatrixXd f = features(clips, n);
  s.held_out = compare(f, real_f, seed);
  s.training = compare(f, training_f, seed);
  if (clips.size() >= 2) s.diversity = diversity(clips);
  s.groups = by_feature_group(f, real_f, seed);
  if (f.rows() >= 2 && real_f.rows() >= 2) s.offsets = feature_offsets(f, real_f, names, GeneratedSet::kOffsets);
  if (f.rows() >= 2 && training_f.rows() >= 2)
    s.offsets_training = feature_offsets(f, training_f, names, GeneratedSet::kOffsets);
  const Eigen::MatrixXd spectrum = power_spectrum(clips);
  s.spectrum_kl = spectrum_kl(real_spectrum, spectrum);
  s.spectrum_kl_training = spectrum_kl(training_spectrum, spectrum);
  return s;
}

double code_mmd(const ad::Tensor<float>& z, const ad::Tensor<float>& draws) {
  ad::Tape<double> tape;
  return mmd(tape.constant(z.cast<double>()), tape.constant(draws.cast<double>())).value()(0, 0);
}

}  // namespace

Evaluation evaluate(const TrainedModel& m, const MotionData& data, const EvaluationOptions& o) {
  Evaluation e;
  const int T = int(m.config.frames);
  const ClipSampler test(data.test, T, 0);
  const std::vector<Clip> grid = test.grid(T);
  const std::vector<Clip> clips = o.max_clips == 0 ? grid : spread(grid, o.max_clips);
  if (clips.size() < 2) throw std::runtime_error("evaluate: fewer than 2 held-out clips");
  e.clips = clips.size(), e.clips_available = grid.size();
  std::vector<Frames> real;
  for (const Clip& c : clips) real.push_back(test.frames_of(c));

  // The training clips as the model saw them (mirror images included, for the baselines that
  // search or fit them) and as the people moved (for the realism references).
  std::vector<Sequence> people;
  for (const Sequence& s : data.train) {
    if (s.mirrored)
      e.mirrored_training = true;
    else
      people.push_back(s);
  }
  const ClipSampler seen(data.train, T, 0);

  // Reconstruction, beside the baselines, per action, and the Euler error.
  // A conditional model's labels: each held-out clip's action; its samples take those in turn, so
  // that they hold the actions as the held-out clips do.
  const std::vector<std::string> real_actions = actions_of(test, clips);
  const ad::Tensor<float> real_labels = m.labels(real_actions);
  const auto labels_in_turn = [&](long n) { return m.labels(in_turn(real_actions, n)); };
  const ad::Tensor<float> z = m.encode(real, real_labels);
  const std::vector<Frames> recon = m.decode_normalized(z, real_labels);
  const auto nearest_begin = std::chrono::steady_clock::now();
  const std::vector<NearestClip> nearest = nearest_clips(real, data.train, o.nearest_stride);
  e.nearest_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - nearest_begin).count();
  // PCA with Z and 2Z numbers, as many as the training clips and their T·D numbers allow.
  std::vector<Frames> pca_fit_clips;
  for (const Clip& c : spread(seen.grid(o.pca_stride), o.max_pca_clips)) pca_fit_clips.push_back(seen.frames_of(c));
  e.pca_clips = long(pca_fit_clips.size());
  e.pca_double_components = std::min({2 * m.config.latent, e.pca_clips - 1, long(T) * m.config.dims});
  e.pca_components = std::min(m.config.latent, e.pca_double_components);
  std::vector<Frames> by_pca, by_pca_double;
  ClipPca pca;
  if (e.pca_components >= 1) {
    const ClipPca pca_double = fit_clip_pca(pca_fit_clips, e.pca_double_components);
    pca = pca_double.with_components(e.pca_components);
    by_pca = pca.reconstruct(real), by_pca_double = pca_double.reconstruct(real);
  }
  pca_fit_clips = {};
  const std::vector<int> dims = metric_dims(m.stats);
  const Frames mean_pose = Frames::Zero(T, m.config.dims);  // 0 in normalized units: the training mean
  const Frames mean_pose_raw = m.stats.unnormalize(mean_pose);
  for (size_t k = 0; k < real.size(); ++k) {
    const Frames truth = m.stats.unnormalize(real[k]);
    Reconstruction r;
    r.clips = 1;
    r.model = joint_distance(recon[k], real[k]);
    r.mean_pose = joint_distance(mean_pose, real[k]);
    r.nearest = nearest[k].error;
    r.still = joint_distance(Frames(real[k].colwise().mean().replicate(T, 1)), real[k]);
    r.pca = by_pca.empty() ? kNaN : joint_distance(by_pca[k], real[k]);
    r.pca_double = by_pca.empty() ? kNaN : joint_distance(by_pca_double[k], real[k]);
    r.euler = euler_error(m.stats.unnormalize(recon[k]), truth, dims).mean();
    r.euler_mean_pose = euler_error(mean_pose_raw, truth, dims).mean();
    r.model_mm = position_error(m.stats.unnormalize(recon[k]), truth);
    r.mean_pose_mm = position_error(mean_pose_raw, truth);
    r.still_mm = position_error(m.stats.unnormalize(Frames(real[k].colwise().mean().replicate(T, 1))), truth);
    r.pca_mm = by_pca.empty() ? kNaN : position_error(m.stats.unnormalize(by_pca[k]), truth);
    e.per_action[test.sequences()[size_t(clips[k].sequence)].action].add(r);
    e.all.add(r);
  }

  // The codes against the prior.
  std::mt19937_64 rng(o.seed);
  e.code_mmd = code_mmd(z, prior_samples(long(clips.size()), m.config.latent, rng));
  // Samples against the held-out clips, and two halves of the training clips against each other
  // (by take: every subject's <action>_1 against its <action>_2, so the halves share people but no
  // frame, whichever files are missing), each side thinned to the same n so that the two compare.
  const std::vector<Frames> samples =
      m.decode_normalized(prior_samples(o.samples, m.config.latent, rng, o.temperature), labels_in_turn(o.samples));
  e.real_diversity = diversity(real);
  const ClipSampler train(people, T, 0);
  std::vector<Frames> training_clips, halves[2];
  std::vector<std::string> training_actions;
  for (const Clip& c : train.grid(T)) {
    training_clips.push_back(train.frames_of(c));
    training_actions.push_back(train.sequences()[size_t(c.sequence)].action);
    halves[train.sequences()[size_t(c.sequence)].index % 2].push_back(training_clips.back());
  }
  // Samples of a Gaussian fitted to the training clips' codes: where the codes are, rather than
  // where the prior says they should be. If these pass for real where the prior's do not, the prior
  // hole is to blame; if they fail as the prior's do, the decoder is.
  std::vector<Frames> fitted;
  const std::vector<Frames> fit_clips = spread(training_clips, o.max_fitted_clips);
  e.fitted_clips = fit_clips.size();
  if (long(fit_clips.size()) > m.config.latent) {
    const CodeDensity density =
        fit_code_density(m.encode(fit_clips, m.labels(spread(training_actions, o.max_fitted_clips))));
    fitted = m.decode_normalized(density.sample(o.samples, rng, o.temperature), labels_in_turn(o.samples));
    e.fitted_code_mmd = code_mmd(z, density.sample(long(clips.size()), rng));
  }
  // PCA's own samples: a Gaussian over its codes, the linear model's counterpart of the prior.
  const std::vector<Frames> pca_samples = by_pca.empty() ? std::vector<Frames>{} : pca.sample(o.samples, rng);

  const size_t n = std::min({samples.size(), real.size(), halves[0].size(), halves[1].size()});
  e.realism_clips = n;
  const Eigen::MatrixXd real_f = features(real, n), training_f = features(training_clips, n);
  e.reference = compare(features(halves[0], n), features(halves[1], n), o.seed);
  // A second reference: the real training clips against the held-out ones. A model that sampled the
  // training people perfectly would score this against a new person, not the halves' level.
  e.new_person = compare(training_f, real_f, o.seed);
  // Without training clips of T frames there is no training spectrum: its KLs are NaN.
  const Eigen::MatrixXd real_spectrum = power_spectrum(real),
                        training_spectrum = training_clips.empty()
                                                ? Eigen::MatrixXd::Zero(real_spectrum.rows(), real_spectrum.cols())
                                                : power_spectrum(training_clips);
  if (!halves[0].empty() && !halves[1].empty())
    e.spectrum_kl_reference = spectrum_kl(power_spectrum(halves[0]), power_spectrum(halves[1]));
  e.spectrum_kl_new_person = spectrum_kl(real_spectrum, training_spectrum);
  const std::vector<std::string> names = clip_feature_names(m.stats.used);
  const auto set = [&](const char* name, const std::vector<Frames>& clips_of_set) {
    return describe(name, clips_of_set, names, real_f, training_f, real_spectrum, training_spectrum, n, o.seed);
  };
  e.samples = set("prior samples", samples);
  e.fitted = set("fitted codes", fitted);
  e.pca_samples = set("PCA samples", pca_samples);
  // The decoder's outputs for the held-out clips' own codes: if these too are told from real
  // motion, the decoder is at fault whatever the code; if not, the prior's samples land where no code is.
  e.reconstructions = set("reconstructions", recon);
  std::vector<double> held_out_nearest;
  for (const NearestClip& c : nearest) held_out_nearest.push_back(c.error);
  const double reference = median(held_out_nearest);
  if (reference > 0) {  // 0 when the held-out clips are in the training data: no scale to read
    e.samples.memorization = median_nearest(samples, data.train, o.nearest_stride) / reference;
    if (!pca_samples.empty())
      e.pca_samples.memorization = median_nearest(pca_samples, data.train, o.nearest_stride) / reference;
  }
  return e;
}

double memorization(const std::vector<Frames>& clips, const std::vector<Frames>& held_out,
                    const std::vector<Sequence>& train, int stride) {
  const double reference = median_nearest(held_out, train, stride);
  return reference > 0 ? median_nearest(clips, train, stride) / reference : kNaN;
}

namespace {

nlohmann::json number_or_null(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

nlohmann::json to_json(const FrechetParts& p) {
  return {{"mean", number_or_null(p.mean)}, {"spread", number_or_null(p.spread)}, {"shape", number_or_null(p.shape)}};
}

}  // namespace

nlohmann::json to_json(const Reconstruction& r) {
  const double n = double(r.clips);
  return {{"clips", r.clips},
          {"reconstruction_error", r.model / n},
          {"mean_pose_error", r.mean_pose / n},
          {"nearest_clip_error", r.nearest / n},
          {"ratio_to_mean_pose", r.model / r.mean_pose},
          {"ratio_to_nearest_clip", number_or_null(r.model / r.nearest)},
          {"still_pose_error", r.still / n},
          {"ratio_to_still_pose", number_or_null(r.model / r.still)},
          {"pca_error", r.pca / n},
          {"ratio_to_pca", number_or_null(r.model / r.pca)},
          {"pca_double_error", r.pca_double / n},
          {"ratio_to_pca_double", number_or_null(r.model / r.pca_double)},
          {"euler_error", r.euler / n},
          {"euler_error_mean_pose", r.euler_mean_pose / n},
          {"position_error_mm", r.model_mm / n},
          {"position_error_mm_mean_pose", r.mean_pose_mm / n},
          {"position_error_mm_still_pose", r.still_mm / n},
          {"position_error_mm_pca", r.pca_mm / n}};
}

nlohmann::json to_json(const Evaluation& e) {
  nlohmann::json j = to_json(e.all);
  j.update({{"per_action", nlohmann::json::object()},
            {"held_out_clips", e.clips},
            {"held_out_clips_available", e.clips_available},
            {"mirrored_training", e.mirrored_training},
            {"nearest_clip_seconds", e.nearest_seconds},
            {"pca_components", e.pca_components},
            {"pca_double_components", e.pca_double_components},
            {"pca_clips", e.pca_clips},
            {"code_mmd", e.code_mmd},
            {"sample_diversity", number_or_null(e.samples.diversity)},
            {"real_diversity", e.real_diversity},
            {"realism_clips", e.realism_clips},
            {"c2st_accuracy", number_or_null(e.samples.held_out.c2st)},
            {"c2st_reference", number_or_null(e.reference.c2st)},
            {"frechet_distance", number_or_null(e.samples.held_out.frechet)},
            {"frechet_reference", number_or_null(e.reference.frechet)},
            {"frechet_reference_parts", to_json(e.reference.frechet_parts)},
            {"c2st_reconstructions", number_or_null(e.reconstructions.held_out.c2st)},
            {"frechet_reconstructions", number_or_null(e.reconstructions.held_out.frechet)},
            {"c2st_training_vs_held_out", number_or_null(e.new_person.c2st)},
            {"frechet_training_vs_held_out", number_or_null(e.new_person.frechet)},
            {"c2st_samples_vs_training", number_or_null(e.samples.training.c2st)},
            {"frechet_samples_vs_training", number_or_null(e.samples.training.frechet)},
            {"fitted_c2st_accuracy", number_or_null(e.fitted.held_out.c2st)},
            {"fitted_frechet_distance", number_or_null(e.fitted.held_out.frechet)},
            {"fitted_diversity", number_or_null(e.fitted.diversity)},
            {"fitted_code_mmd", number_or_null(e.fitted_code_mmd)},
            {"spectrum_kl_reference", number_or_null(e.spectrum_kl_reference)},
            {"spectrum_kl_training_vs_held_out", number_or_null(e.spectrum_kl_new_person)},
            {"c2st_by_feature", nlohmann::json::object()},
            {"sample_to_real_by_feature", nlohmann::json::object()}});
  for (const auto& [action, r] : e.per_action) j["per_action"][action] = to_json(r);
  // The historical names of the prior samples', the reconstructions' and the fitted codes' groups.
  const std::vector<std::pair<const GeneratedSet*, std::string>> named = {
      {&e.samples, "sample"}, {&e.reconstructions, "reconstruction"}, {&e.fitted, "fitted"}, {&e.pca_samples, "pca"}};
  for (const auto& [s, prefix] : named) {
    const std::string c2st_key = prefix == "sample"           ? "c2st_by_feature"
                                 : prefix == "reconstruction" ? "c2st_reconstructions_by_feature"
                                                              : prefix + "_c2st_by_feature";
    for (size_t g = 0; g < s->groups.size(); ++g) {
      j[c2st_key][s->groups[g].name] = number_or_null(s->groups[g].c2st);
      if (g > 0) j[prefix + "_to_real_by_feature"][s->groups[g].name] = number_or_null(s->groups[g].ratio);
    }
  }
  j["generated"] = nlohmann::json::object();
  for (const auto& [s, prefix] : named) {
    j["generated"][prefix] = {{"name", s->name},
                              {"c2st_held_out", number_or_null(s->held_out.c2st)},
                              {"frechet_held_out", number_or_null(s->held_out.frechet)},
                              {"c2st_training", number_or_null(s->training.c2st)},
                              {"frechet_training", number_or_null(s->training.frechet)},
                              {"frechet_training_parts", to_json(s->training.frechet_parts)},
                              {"frechet_held_out_parts", to_json(s->held_out.frechet_parts)},
                              {"diversity", number_or_null(s->diversity)},
                              {"spectrum_kl", number_or_null(s->spectrum_kl)},
                              {"spectrum_kl_training", number_or_null(s->spectrum_kl_training)},
                              {"memorization", number_or_null(s->memorization)}};
    for (const auto& [key, offsets] :
         {std::pair{"offsets_held_out", &s->offsets}, {"offsets_training", &s->offsets_training}}) {
      j["generated"][prefix][key] = nlohmann::json::array();
      for (const FeatureOffset& f : *offsets)
        j["generated"][prefix][key].push_back({{"feature", f.feature}, {"shift", f.shift}, {"spread", f.spread}});
    }
  }
  return j;
}

}  // namespace wae
