#include "wae/motion/bvh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "nn/io/atomic_file.hpp"
#include "nn/io/read_file.hpp"
#include "nn/io/text.hpp"
#include "wae/motion/pi.hpp"
#include "wae/motion/rotation.hpp"

namespace wae {

namespace {

constexpr double kDegPerRad = 180.0 / kPi;

// The axes (0 = X, 1 = Y, 2 = Z) of an order such as "ZXY".
std::array<int, 3> order_axes(const std::string& order) {
  std::array<int, 3> axes{};
  bool seen[3] = {false, false, false};
  bool ok = order.size() == 3;
  for (std::size_t n = 0; ok && n < 3; ++n) {
    const char c = order[n];
    const int a = (c == 'X' || c == 'x') ? 0 : (c == 'Y' || c == 'y') ? 1 : (c == 'Z' || c == 'z') ? 2 : -1;
    ok = a >= 0 && !seen[a];
    if (ok) {
      seen[a] = true;
      axes[n] = a;
    }
  }
  if (!ok) throw std::invalid_argument(fmt::format("rotation order \"{}\" is not a permutation of XYZ", order));
  return axes;
}

// The column-vector rotation by `angle` (radians) about axis 0, 1 or 2.
Eigen::Matrix3d axis_rotation(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // the plane rotated, in right-handed order
  R(u, u) = c;
  R(u, w) = -s;
  R(w, u) = s;
  R(w, w) = c;
  return R;
}

// Plain decimal with `decimals` digits after the point, never an exponent, and no "-0.000000".
std::string num(double x, int decimals = 6) {
  if (std::abs(x) < 0.5 * std::pow(10.0, -decimals)) x = 0.0;
  return fmt::format("{:.{}f}", x, decimals);
}

const char* channel_name(int axis, bool rotation) {
  static const char* names[2][3] = {{"Xposition", "Yposition", "Zposition"}, {"Xrotation", "Yrotation", "Zrotation"}};
  return names[rotation ? 1 : 0][axis];
}

// ---- reading ----

struct Token {
  std::string_view text;
  int line;  // 1-based
};

[[noreturn]] void fail(const std::string& source, int line, const std::string& what) {
  throw std::runtime_error(fmt::format("{}:{}: {}", source, line, what));
}

bool parse_number(std::string_view word, double& x) { return io::to_number(word, x) == io::NumberStatus::ok; }

class HierarchyParser {
 public:
  HierarchyParser(std::vector<Token> tokens, std::string source, int last_line)
      : tokens_(std::move(tokens)), source_(std::move(source)), last_line_(last_line) {}

  // HIERARCHY (ROOT ...)+ ; returns the index of the MOTION token's line.
  int parse(std::vector<BvhNode>& nodes) {
    expect("HIERARCHY");
    if (peek() != "ROOT") fail_here(fmt::format("expected ROOT, got {}", quoted(peek())));
    while (peek() == "ROOT") {
      next();
      node(nodes, -1, false);
    }
    if (peek() != "MOTION") fail_here(fmt::format("expected ROOT or MOTION, got {}", quoted(peek())));
    return tokens_[pos_].line;
  }

 private:
  std::string_view peek() const { return pos_ < tokens_.size() ? tokens_[pos_].text : std::string_view(); }
  int line() const { return pos_ < tokens_.size() ? tokens_[pos_].line : last_line_; }
  Token next() {
    if (pos_ >= tokens_.size()) fail(source_, last_line_, "unexpected end of file in HIERARCHY");
    return tokens_[pos_++];
  }
  static std::string quoted(std::string_view s) { return s.empty() ? "the end of the file" : fmt::format("\"{}\"", s); }
  [[noreturn]] void fail_here(const std::string& what) const { fail(source_, line(), what); }
  void expect(std::string_view word) {
    if (peek() != word) fail_here(fmt::format("expected {}, got {}", word, quoted(peek())));
    next();
  }
  double number(const char* what) {
    if (pos_ >= tokens_.size()) fail_here(fmt::format("expected {} (a number), got the end of the file", what));
    double x = 0;
    if (!parse_number(peek(), x)) fail_here(fmt::format("expected {} (a number), got \"{}\"", what, peek()));
    next();
    return x;
  }

  // After ROOT / JOINT (or End Site): name, {, OFFSET, CHANNELS, children, }.
  void node(std::vector<BvhNode>& nodes, int parent, bool end_site) {
    BvhNode n;
    n.parent = parent;
    n.end_site = end_site;
    const int keyword_line = tokens_[pos_ - 1].line;
    if (end_site) {
      n.name = nodes[parent].name + "_End";
    } else {
      // The name is the rest of the keyword's line (up to a "{"): some files have spaces in names.
      std::string name;
      while (pos_ < tokens_.size() && tokens_[pos_].line == keyword_line && peek() != "{") {
        if (!name.empty()) name += ' ';
        name += std::string(next().text);
      }
      if (name.empty()) fail(source_, keyword_line, "a ROOT or JOINT needs a name");
      n.name = name;
    }
    expect("{");
    expect("OFFSET");
    n.offset.x() = number("OFFSET x");
    n.offset.y() = number("OFFSET y");
    n.offset.z() = number("OFFSET z");
    if (!end_site) {
      if (peek() == "CHANNELS") {
        next();
        const double count = number("the number of CHANNELS");
        if (count < 0 || count > 6 || count != std::floor(count))
          fail_here(fmt::format("CHANNELS count must be an integer 0..6, got {}", count));
        for (int c = 0; c < static_cast<int>(count); ++c) n.channels.push_back(channel(n.name));
      }
    }
    const int index = static_cast<int>(nodes.size());
    nodes.push_back(std::move(n));
    while (true) {
      if (pos_ >= tokens_.size())
        fail_here(fmt::format("unexpected end of file: \"{}\" has no closing }}", nodes[index].name));
      const std::string_view word = peek();
      if (word == "}") {
        next();
        return;
      }
      if (end_site) fail_here(fmt::format("an End Site holds only an OFFSET; expected }}, got {}", quoted(word)));
      if (word == "JOINT") {
        next();
        node(nodes, index, false);
      } else if (word == "End") {
        next();
        expect("Site");
        node(nodes, index, true);
      } else {
        fail_here(fmt::format("expected JOINT, End Site or }} in \"{}\", got {}", nodes[index].name, quoted(word)));
      }
    }
  }

  BvhChannel channel(const std::string& joint) {
    static const std::pair<const char*, BvhChannel> known[] = {
        {"Xposition", BvhChannel::Xposition}, {"Yposition", BvhChannel::Yposition},
        {"Zposition", BvhChannel::Zposition}, {"Xrotation", BvhChannel::Xrotation},
        {"Yrotation", BvhChannel::Yrotation}, {"Zrotation", BvhChannel::Zrotation}};
    const std::string_view word = peek();
    for (const auto& [name, c] : known)
      if (word == name) {
        next();
        return c;
      }
    fail_here(fmt::format("unknown channel {} of \"{}\" (expected Xposition .. Zrotation)", quoted(word), joint));
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::string source_;
  int last_line_;
};

void require_number_after(const std::vector<std::string_view>& words, std::size_t at, const std::string& source,
                          int line, const char* what, double& x) {
  if (words.size() != at + 1 || !parse_number(words[at], x))
    fail(source, line, fmt::format("expected \"{} <number>\"", what));
}

}  // namespace

Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, const std::string& order) {
  const std::array<int, 3> a = order_axes(order);
  // R = R_c1(a1) · R_c2(a2) · R_c3(a3)
  return axis_rotation(a[0], angles(0)) * axis_rotation(a[1], angles(1)) * axis_rotation(a[2], angles(2));
}

Eigen::Vector3d matrix_to_euler_order(const Eigen::Matrix3d& R, const std::string& order) {
  const std::array<int, 3> a = order_axes(order);
  const int i = a[0], j = a[1], k = a[2];
  // s = +1 for the cyclic orders XYZ, YZX, ZXY; then R(i, k) = s·sin a2 and, with a1 removed,
  // M = R_i(a1)ᵀ R = R_j(a2) R_k(a3) has M(j, i) = s·sin a3, M(j, j) = cos a3.
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double cos2 = std::hypot(R(i, i), R(i, j));
  const double a2 = std::atan2(s * R(i, k), cos2);
  // R(j, k) = −s·sin a1·cos a2, R(k, k) = cos a1·cos a2; in gimbal lock a1 is undefined: take 0.
  const double a1 = cos2 < 1e-12 ? 0.0 : std::atan2(-s * R(j, k), R(k, k));
  const Eigen::Matrix3d M = axis_rotation(i, a1).transpose() * R;
  const double a3 = std::atan2(s * M(j, i), M(j, j));
  return Eigen::Vector3d(a1, a2, a3);
}

std::string h36m_to_bvh(const Frames& frames, const BvhWriteOptions& options) {
  if (frames.cols() != kFrameDims)
    throw std::invalid_argument(
        fmt::format("h36m_to_bvh: frames must be [T, {}], got [{}, {}]", kFrameDims, frames.rows(), frames.cols()));
  if (!frames.allFinite()) throw std::invalid_argument("h36m_to_bvh: frames hold a NaN or an infinity");
  const std::array<int, 3> axes = order_axes(options.rotation_order);
  const std::array<int, 3> root_axes = order_axes(options.root_rotation_order);
  if (!(options.frame_time > 0.0) || !std::isfinite(options.frame_time))
    throw std::invalid_argument(fmt::format("h36m_to_bvh: frame_time must be positive, got {}", options.frame_time));
  if (!(options.units_per_mm > 0.0) || !std::isfinite(options.units_per_mm))
    throw std::invalid_argument(
        fmt::format("h36m_to_bvh: units_per_mm must be positive, got {}", options.units_per_mm));

  // Lengths keep a micrometre whatever the unit: 6 decimals in mm, 9 in metres.
  const int decimals = 6 + static_cast<int>(std::ceil(std::max(0.0, -std::log10(options.units_per_mm) - 1e-9)));
  auto length = [&](double mm) { return num(mm * options.units_per_mm, decimals); };

  const auto& joints = h36m_skeleton();
  std::array<std::vector<int>, kNumJoints> children;
  for (int j = 1; j < kNumJoints; ++j) children[joints[j].parent].push_back(j);

  std::string rotations, root_rotations;
  for (int a : axes) rotations += fmt::format(" {}", channel_name(a, true));
  for (int a : root_axes) root_rotations += fmt::format(" {}", channel_name(a, true));

  std::string out = "HIERARCHY\n";
  std::vector<int> order;  // the JOINTs with channels, in file order
  // Depth first from the root; H3.6M's data order is already this order.
  auto write_joint = [&](auto&& self, int j, int depth) -> void {
    const std::string pad(static_cast<std::size_t>(depth) * 2, ' ');
    const Eigen::RowVector3d& off = joints[j].offset;
    const std::string offset = fmt::format("OFFSET {} {} {}", length(off.x()), length(off.y()), length(off.z()));
    if (children[j].empty()) {
      out += fmt::format("{}End Site\n{}{{\n{}  {}\n{}}}\n", pad, pad, pad, offset, pad);
      return;
    }
    out += fmt::format("{}{} {}\n{}{{\n{}  {}\n", pad, j == 0 ? "ROOT" : "JOINT", joints[j].name, pad, pad, offset);
    if (j == 0)
      out += fmt::format("{}  CHANNELS 6 Xposition Yposition Zposition{}\n", pad, root_rotations);
    else
      out += fmt::format("{}  CHANNELS 3{}\n", pad, rotations);
    order.push_back(j);
    for (int c : children[j]) self(self, c, depth + 1);
    out += fmt::format("{}}}\n", pad);
  };
  write_joint(write_joint, 0, 0);

  const Frames motion = options.integrate_root ? integrate_root(frames, options.root_steps_per_frame) : frames;
  out += fmt::format("MOTION\nFrames: {}\nFrame Time: {}\n", motion.rows(), num(options.frame_time));
  for (Eigen::Index t = 0; t < motion.rows(); ++t) {
    std::string line;
    for (int c = 0; c < 3; ++c) line += length(motion(t, c)) + ' ';
    for (std::size_t n = 0; n < order.size(); ++n) {
      const int j = order[n];
      const Eigen::Vector3d r(motion(t, expmap_dim(j)), motion(t, expmap_dim(j) + 1), motion(t, expmap_dim(j) + 2));
      // Row-vector local rotation R → column-vector Rᵀ.
      const std::string& rotation_order = j == 0 ? options.root_rotation_order : options.rotation_order;
      const Eigen::Vector3d e = matrix_to_euler_order(expmap_to_matrix(r).transpose(), rotation_order);
      line += fmt::format("{} {} {}", num(e(0) * kDegPerRad), num(e(1) * kDegPerRad), num(e(2) * kDegPerRad));
      line += n + 1 < order.size() ? ' ' : '\n';
    }
    out += line;
  }
  return out;
}

void write_bvh(const std::string& path, const Frames& frames, const BvhWriteOptions& options) {
  io::write_file_atomically(path, h36m_to_bvh(frames, options));
}

Bvh parse_bvh(std::string_view text, const std::string& source) {
  const std::vector<io::Line> lines = io::lines(text);
  // Tokens of the hierarchy, up to and including the MOTION keyword.
  std::vector<Token> tokens;
  std::size_t motion_line = lines.size();
  for (std::size_t n = 0; n < lines.size() && motion_line == lines.size(); ++n) {
    for (std::string_view w : io::split_words(lines[n].text)) {
      tokens.push_back({w, static_cast<int>(lines[n].number)});
      if (w == "MOTION") {
        motion_line = n;
        break;
      }
    }
  }
  // End-of-file errors name the last line (a final newline does not start another).
  const int last_line = std::max(1, static_cast<int>(lines.size()));
  Bvh bvh;
  HierarchyParser(std::move(tokens), source, last_line).parse(bvh.nodes);
  int channels = 0;
  for (BvhNode& n : bvh.nodes) {
    n.first_channel = channels;
    channels += static_cast<int>(n.channels.size());
  }

  // MOTION: "Frames: N", "Frame Time: t", then N lines of `channels` numbers (blank lines skipped).
  std::size_t n = motion_line + 1;
  auto next_line = [&]() -> std::vector<std::string_view> {
    while (n < lines.size()) {
      std::vector<std::string_view> words = io::split_words(lines[n++].text);
      if (!words.empty()) return words;
    }
    return {};
  };
  std::vector<std::string_view> words = next_line();
  double frames = 0;
  if (words.empty() || words[0] != "Frames:")
    fail(source, static_cast<int>(n), "expected \"Frames: <number>\" after MOTION");
  require_number_after(words, 1, source, static_cast<int>(n), "Frames:", frames);
  if (frames < 0 || frames != std::floor(frames) || frames > 1e8)
    fail(source, static_cast<int>(n), fmt::format("Frames must be a count, got {}", words[1]));
  words = next_line();
  if (words.size() < 2 || words[0] != "Frame" || words[1] != "Time:")
    fail(source, static_cast<int>(n), "expected \"Frame Time: <seconds>\"");
  require_number_after(words, 2, source, static_cast<int>(n), "Frame Time:", bvh.frame_time);
  if (!(bvh.frame_time > 0.0))
    fail(source, static_cast<int>(n), fmt::format("Frame Time must be positive, got {}", words[2]));

  const Eigen::Index T = static_cast<Eigen::Index>(frames);
  bvh.motion.resize(T, channels);
  for (Eigen::Index t = 0; t < T; ++t) {
    words = next_line();
    const int line = static_cast<int>(n);
    if (words.empty())
      fail(source, last_line, fmt::format("the file ends after {} of the {} frames that \"Frames:\" promises", t, T));
    if (static_cast<int>(words.size()) != channels)
      fail(source, line,
           fmt::format("frame {} has {} values, the hierarchy has {} channels", t, words.size(), channels));
    for (int c = 0; c < channels; ++c)
      if (!parse_number(words[static_cast<std::size_t>(c)], bvh.motion(t, c)))
        fail(source, line,
             fmt::format("value {} of frame {} is not a number: \"{}\"", c + 1, t, words[static_cast<std::size_t>(c)]));
  }
  words = next_line();
  if (!words.empty())
    fail(source, static_cast<int>(n), fmt::format("more frame lines than the {} that \"Frames:\" announces", T));
  return bvh;
}

Bvh read_bvh(const std::string& path) { return parse_bvh(io::read_file(path), path); }

std::vector<JointPositions> bvh_positions(const Bvh& bvh) {
  const int J = static_cast<int>(bvh.nodes.size());
  std::vector<JointPositions> out;
  out.reserve(static_cast<std::size_t>(bvh.motion.rows()));
  std::vector<Eigen::Matrix3d> R(static_cast<std::size_t>(J));
  for (Eigen::Index t = 0; t < bvh.motion.rows(); ++t) {
    JointPositions p(J, 3);
    for (int n = 0; n < J; ++n) {
      const BvhNode& node = bvh.nodes[static_cast<std::size_t>(n)];
      Eigen::Vector3d translation = node.offset.transpose();
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      for (std::size_t c = 0; c < node.channels.size(); ++c) {
        const double v = bvh.motion(t, node.first_channel + static_cast<int>(c));
        const int kind = static_cast<int>(node.channels[c]);
        if (kind < 3)
          translation(kind) += v;
        else
          local = local * axis_rotation(kind - 3, v / kDegPerRad);  // R = R_c1 · R_c2 · R_c3
      }
      // global = parent_global · T(translation) · R_local
      if (node.parent < 0) {
        R[static_cast<std::size_t>(n)] = local;
        p.row(n) = translation.transpose();
      } else {
        const Eigen::Matrix3d& Rp = R[static_cast<std::size_t>(node.parent)];
        R[static_cast<std::size_t>(n)] = Rp * local;
        p.row(n) = p.row(node.parent) + (Rp * translation).transpose();
      }
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace wae
