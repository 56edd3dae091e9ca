// The safetensors reader and writer, and atomic file writes.
//
// What we write is read back by an independent reader written here from the format's
// specification alone; what we read includes hand-built files, valid and damaged in every way the
// format forbids, each of which must throw an error naming the file (and the tensor). Over 400
// lines: one test per way a file can be damaged.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>
#include <nlohmann/json.hpp>

#include "nn/io/atomic_file.hpp"
#include "nn/safetensors.hpp"
#include "tests/temporary_files.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// ---- the independent reader: the specification, and nothing of the library's code ----
// [u64 little-endian N][N bytes of JSON header][data]; each header entry is
// {"dtype", "shape", "data_offsets": [begin, end)} relative to the data's start.

struct SpecTensor {
  std::string dtype;
  std::vector<std::int64_t> shape;
  std::uint64_t begin = 0, end = 0;
  std::vector<double> values;       // decoded from the bytes
  std::vector<std::uint64_t> bits;  // the raw little-endian words, for bit-exact comparison
};

struct SpecFile {
  std::uint64_t header_length = 0;
  std::size_t data_size = 0;
  std::map<std::string, SpecTensor> tensors;
  json metadata;
};

std::vector<unsigned char> file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::uint64_t little_endian(const unsigned char* p, int n) {
  std::uint64_t u = 0;
  for (int k = 0; k < n; ++k) u |= std::uint64_t(p[k]) << (8 * k);
  return u;
}

SpecFile read_by_spec(const fs::path& path) {
  const std::vector<unsigned char> bytes = file_bytes(path);
  SpecFile f;
  if (bytes.size() < 8) throw std::runtime_error("spec reader: short file");
  f.header_length = little_endian(bytes.data(), 8);
  if (f.header_length > bytes.size() - 8) throw std::runtime_error("spec reader: header past the end");
  const std::string header_text(bytes.begin() + 8, bytes.begin() + 8 + std::ptrdiff_t(f.header_length));
  const json header = json::parse(header_text);
  const unsigned char* data = bytes.data() + 8 + f.header_length;
  f.data_size = bytes.size() - 8 - f.header_length;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      f.metadata = entry;
      continue;
    }
    SpecTensor t;
    t.dtype = entry.at("dtype").get<std::string>();
    t.shape = entry.at("shape").get<std::vector<std::int64_t>>();
    t.begin = entry.at("data_offsets").at(0).get<std::uint64_t>();
    t.end = entry.at("data_offsets").at(1).get<std::uint64_t>();
    if (t.end > f.data_size || t.end < t.begin) throw std::runtime_error("spec reader: bad offsets");
    const int width = t.dtype == "F32" ? 4 : t.dtype == "F64" ? 8 : 0;
    if (width == 0) throw std::runtime_error("spec reader: dtype " + t.dtype);
    for (std::uint64_t at = t.begin; at + width <= t.end; at += width) {
      const std::uint64_t word = little_endian(data + at, width);
      t.bits.push_back(word);
      if (width == 4) {
        const std::uint32_t w32 = std::uint32_t(word);
        float x;
        std::memcpy(&x, &w32, 4);
        t.values.push_back(x);
      } else {
        double x;
        std::memcpy(&x, &word, 8);
        t.values.push_back(x);
      }
    }
    f.tensors.emplace(name, t);
  }
  return f;
}

std::uint64_t bits_of(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}
std::uint64_t bits_of(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, 8);
  return u;
}

// ---- hand-built files ----

std::string u64_bytes(std::uint64_t n) {
  std::string s(8, '\0');
  for (int k = 0; k < 8; ++k) s[k] = char((n >> (8 * k)) & 0xff);
  return s;
}
std::string f32_bytes(const std::vector<float>& xs) {
  std::string s;
  for (float x : xs)
    for (int k = 0; k < 4; ++k) s += char((bits_of(x) >> (8 * k)) & 0xff);
  return s;
}
std::string f64_bytes(const std::vector<double>& xs) {
  std::string s;
  for (double x : xs)
    for (int k = 0; k < 8; ++k) s += char((bits_of(x) >> (8 * k)) & 0xff);
  return s;
}

void write_raw(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A file with the given header text and data, its length field the header's true length.
void write_file(const fs::path& path, const std::string& header, const std::string& data) {
  write_raw(path, u64_bytes(header.size()) + header + data);
}

class Safetensors : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("mwae_safetensors_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  // read_safetensors(path) must throw std::runtime_error whose message names the file and holds
  // each fragment.
  void expect_error(const std::string& path, const std::vector<std::string>& fragments) {
    try {
      nn::read_safetensors(path);
      ADD_FAILURE() << "no error reading " << path;
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(path), std::string::npos) << message;
      for (const std::string& f : fragments)
        EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' not in: " << message;
    }
  }

  fs::path dir_;
};

// ---- writing, read back by the specification ----

TEST(ShapeText, AsTheErrorsWriteIt) {
  EXPECT_EQ(nn::shape_text({3, 4}), "[3, 4]");
  EXPECT_EQ(nn::shape_text({7}), "[7]");
  EXPECT_EQ(nn::shape_text({}), "[]");
}

TEST_F(Safetensors, WrittenFileReadsBackBySpecificationBitForBit) {
  const std::vector<float> w = {1.5f, -0.0f, 3.14159274f, 1e-40f /* subnormal */, -2.5e30f, 7.0f};
  const std::vector<double> b = {0.1, -1e300, 4.9e-324, 2.0 / 3.0};
  const double scalar = -42.25;
  const std::vector<float> empty;
  nn::write_safetensors(file("m.safetensors"),
                        {{"encoder.weight_ih_l0", {2, 3}, w.data()},
                         {"encoder.bias", {4}, b.data()},
                         {"scale", {}, &scalar},
                         {"nothing", {0, 3}, empty.data()}},
                        {{"step", "1200"}, {"note", "héllo \"quoted\""}});

  const SpecFile f = read_by_spec(file("m.safetensors"));
  ASSERT_EQ(f.tensors.size(), 4u);
  EXPECT_EQ(f.header_length % 8, 0u) << "data should start 8-byte aligned";
  EXPECT_EQ(f.data_size, 6 * 4 + 4 * 8 + 8u);

  const SpecTensor& tw = f.tensors.at("encoder.weight_ih_l0");
  EXPECT_EQ(tw.dtype, "F32");
  EXPECT_EQ(tw.shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(tw.begin, 0u);  // data in the order given
  EXPECT_EQ(tw.end, 24u);
  ASSERT_EQ(tw.bits.size(), w.size());
  for (std::size_t k = 0; k < w.size(); ++k) EXPECT_EQ(tw.bits[k], bits_of(w[k])) << k;

  const SpecTensor& tb = f.tensors.at("encoder.bias");
  EXPECT_EQ(tb.dtype, "F64");
  EXPECT_EQ(tb.shape, (std::vector<std::int64_t>{4}));
  EXPECT_EQ(tb.begin, 24u);
  EXPECT_EQ(tb.end, 56u);
  ASSERT_EQ(tb.bits.size(), b.size());
  for (std::size_t k = 0; k < b.size(); ++k) EXPECT_EQ(tb.bits[k], bits_of(b[k])) << k;

  const SpecTensor& ts = f.tensors.at("scale");
  EXPECT_EQ(ts.dtype, "F64");
  EXPECT_TRUE(ts.shape.empty());
  ASSERT_EQ(ts.values.size(), 1u);
  EXPECT_EQ(ts.values[0], scalar);

  const SpecTensor& tn = f.tensors.at("nothing");
  EXPECT_EQ(tn.shape, (std::vector<std::int64_t>{0, 3}));
  EXPECT_EQ(tn.begin, tn.end);

  EXPECT_EQ(f.metadata, (json{{"step", "1200"}, {"note", "héllo \"quoted\""}}));
}

TEST_F(Safetensors, NoMetadataWritesNoMetadataEntry) {
  const float x = 1;
  nn::write_safetensors(file("m.safetensors"), {{"x", {1}, &x}});
  EXPECT_TRUE(read_by_spec(file("m.safetensors")).metadata.is_null());
  EXPECT_TRUE(nn::read_safetensors(file("m.safetensors")).metadata().empty());
}

TEST_F(Safetensors, WriteAndReadRoundTripConvertsBetweenPrecisions) {
  const std::vector<float> w = {0.1f, -2.0f, 1e-38f};
  const std::vector<double> d = {0.1, -1e-300, 12345.678901234567};
  nn::write_safetensors(file("m.safetensors"), {{"w", {3}, w.data()}, {"d", {1, 3}, d.data()}}, {{"k", "v"}});
  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  EXPECT_EQ(f.metadata(), (std::map<std::string, std::string>{{"k", "v"}}));
  ASSERT_EQ(f.tensors().size(), 2u);
  EXPECT_EQ(f.tensors()[0].name, "w");  // in data order
  EXPECT_EQ(f.at("d").shape, (std::vector<std::int64_t>{1, 3}));
  EXPECT_EQ(f.at("d").dtype, nn::DType::F64);

  std::vector<double> w_as_double = f.values("w");
  for (std::size_t k = 0; k < w.size(); ++k) EXPECT_EQ(w_as_double[k], double(w[k]));  // F32 → double is exact
  std::vector<float> d_as_float(3);
  f.copy_values("d", d_as_float.data(), 3);
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_EQ(d_as_float[k], float(d[k]));  // F64 → float rounds
  std::vector<double> d_back(3);
  f.copy_values("d", d_back.data(), 3);
  EXPECT_EQ(d_back, d);

  std::vector<float> wrong_count(2);
  EXPECT_THROW(f.copy_values("w", wrong_count.data(), 2), std::invalid_argument);
  EXPECT_EQ(f.find("absent"), nullptr);
  EXPECT_THROW(f.at("absent"), std::runtime_error);
}

TEST_F(Safetensors, ReadsAHandBuiltFileWithPaddingAndDataOutOfHeaderOrder) {
  // Header keys sorted one way, data laid out another; trailing spaces pad the header.
  const std::string header = R"({"a": {"dtype": "F64", "shape": [2], "data_offsets": [8, 24]},)"
                             R"( "b": {"dtype": "F32", "shape": [1, 2], "data_offsets": [0, 8]},)"
                             R"( "__metadata__": {"format": "pt"}}      )";
  write_file(file("h.safetensors"), header, f32_bytes({-1.25f, 2.5f}) + f64_bytes({3.0, -0.5}));
  const nn::SafetensorsFile f = nn::read_safetensors(file("h.safetensors"));
  ASSERT_EQ(f.tensors().size(), 2u);
  EXPECT_EQ(f.tensors()[0].name, "b");
  EXPECT_EQ(f.values("a"), (std::vector<double>{3.0, -0.5}));
  EXPECT_EQ(f.values("b"), (std::vector<double>{-1.25, 2.5}));
  EXPECT_EQ(f.metadata().at("format"), "pt");
}

TEST_F(Safetensors, F64BeyondFloatRangeRefusesToLoadIntoFloat) {
  const std::vector<double> d = {1.0, 1e300};
  nn::write_safetensors(file("m.safetensors"), {{"big", {2}, d.data()}});
  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  EXPECT_TRUE(f.finite_as("big", nn::DType::F64));
  EXPECT_FALSE(f.finite_as("big", nn::DType::F32));
  std::vector<float> out(2);
  try {
    f.copy_values("big", out.data(), 2);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'big'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not fit in float"), std::string::npos) << e.what();
  }
}

TEST_F(Safetensors, NonFiniteValuesAreReportedByFiniteAs) {
  const std::vector<float> x = {1, std::numeric_limits<float>::quiet_NaN()};
  const std::vector<float> y = {1, -std::numeric_limits<float>::infinity()};
  const std::vector<float> z = {1, std::numeric_limits<float>::max()};
  nn::write_safetensors(file("m.safetensors"), {{"x", {2}, x.data()}, {"y", {2}, y.data()}, {"z", {2}, z.data()}});
  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  EXPECT_FALSE(f.finite_as("x", nn::DType::F32));
  EXPECT_FALSE(f.finite_as("y", nn::DType::F64));
  EXPECT_TRUE(f.finite_as("z", nn::DType::F32));
  EXPECT_TRUE(std::isnan(f.values("x")[1]));  // read as they are: judging them is the caller's business
}

TEST_F(Safetensors, AnOpenFileKeepsReadingWhatItOpenedWhenReplaced) {
  const std::vector<float> old_values = {1, 2, 3}, new_values = {4, 5, 6, 7};
  nn::write_safetensors(file("m.safetensors"), {{"w", {3}, old_values.data()}});
  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  nn::write_safetensors(file("m.safetensors"), {{"w", {4}, new_values.data()}});  // atomically, by rename
  EXPECT_EQ(f.values("w"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(nn::read_safetensors(file("m.safetensors")).values("w"), (std::vector<double>{4, 5, 6, 7}));
}

TEST_F(Safetensors, LargeTensorsAreReadInChunks) {
  std::vector<float> w(100003);  // several read chunks, the last one partial
  for (std::size_t k = 0; k < w.size(); ++k) w[k] = float(k) * 0.5f - 7.0f;
  const std::vector<double> b = {1, 2};
  nn::write_safetensors(file("m.safetensors"), {{"b", {2}, b.data()}, {"w", {100003}, w.data()}});
  const nn::SafetensorsFile f = nn::read_safetensors(file("m.safetensors"));
  std::vector<float> back(w.size());
  f.copy_values("w", back.data(), back.size());
  EXPECT_EQ(back, w);
  const SpecFile spec = read_by_spec(file("m.safetensors"));
  ASSERT_EQ(spec.tensors.at("w").values.size(), w.size());
  for (std::size_t k = 0; k < w.size(); k += 997) EXPECT_EQ(spec.tensors.at("w").values[k], double(w[k])) << k;
}

TEST_F(Safetensors, WriterRefusesBadTensorsAndWritesNothing) {
  const float x[2] = {1, 2};
  const std::string path = file("w.safetensors");
  using V = std::vector<nn::TensorView>;
  EXPECT_THROW(nn::write_safetensors(path, V{{"", {2}, x}}), std::invalid_argument);
  EXPECT_THROW(nn::write_safetensors(path, V{{"a", {2}, x}, {"a", {2}, x}}), std::invalid_argument);
  EXPECT_THROW(nn::write_safetensors(path, V{{"__metadata__", {2}, x}}), std::invalid_argument);
  EXPECT_THROW(nn::write_safetensors(path, V{{"a", {-2}, x}}), std::invalid_argument);
  EXPECT_THROW(nn::write_safetensors(path, V{{"a", {2}, static_cast<const float*>(nullptr)}}), std::invalid_argument);
  EXPECT_THROW(nn::write_safetensors(path, V{{"\xff\xfe", {2}, x}}), std::invalid_argument);  // not UTF-8
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(temporary_files(path).empty());
}

// ---- damaged and foreign files ----

const char* kGood = R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})";

TEST_F(Safetensors, MissingFileAndDirectory) {
  expect_error(file("absent.safetensors"), {"cannot open", "No such file"});
  expect_error(dir_.string(), {"not a regular file"});
}

TEST_F(Safetensors, TruncatedBeforeTheLength) {
  write_raw(file("empty"), "");
  expect_error(file("empty"), {"truncated"});
  write_raw(file("five"), std::string("\x10\0\0\0\0", 5));
  expect_error(file("five"), {"truncated"});
}

TEST_F(Safetensors, HeaderLengthPastTheEnd) {
  write_raw(file("long"), u64_bytes(1000) + kGood + f32_bytes({1, 2}));
  expect_error(file("long"), {"header length 1000", "past the end"});
  write_raw(file("huge"), u64_bytes(~std::uint64_t(0)) + kGood);  // must not overflow 8 + N
  expect_error(file("huge"), {"past the end"});
  // A file cut short in its data: the offsets now run past the end.
  write_file(file("cut"), kGood, f32_bytes({1}));
  expect_error(file("cut"), {"tensor 't'", "past the end of the data"});
}

TEST_F(Safetensors, MalformedJson) {
  write_file(file("a"), R"({"t": {"dtype": "F32", )", "");
  expect_error(file("a"), {"not valid JSON"});
  write_file(file("b"), "[1, 2]", "");
  expect_error(file("b"), {"not a JSON object"});
  write_file(file("c"), "", "");
  expect_error(file("c"), {"not valid JSON"});
  write_file(file("d"), std::string(R"({"t": {"dtype": "F32", "shape": [0], "data_offsets": [0, 0]}})") + "xx", "");
  expect_error(file("d"), {"not valid JSON"});
  write_file(file("e"), "{\"\xff\": 1}", "");  // not UTF-8
  expect_error(file("e"), {"not valid JSON"});
  write_file(file("f"), R"({"t": 1, "t": 2})", "");
  expect_error(file("f"), {"'t' twice"});
}

TEST_F(Safetensors, MalformedEntries) {
  write_file(file("a"), R"({"t": [1]})", "");
  expect_error(file("a"), {"tensor 't'", "not an object"});
  write_file(file("b"), R"({"t": {"dtype": "F32", "shape": [2]}})", f32_bytes({1, 2}));
  expect_error(file("b"), {"tensor 't'", "'data_offsets' is missing"});
  write_file(file("c"), R"({"t": {"dtype": "F32", "shape": [-2], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("c"), {"tensor 't'", "shape", "-2"});
  write_file(file("d"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [0.0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("d"), {"tensor 't'", "data_offsets"});
  write_file(file("e"), R"({"t": {"dtype": "F32", "shape": 2, "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("e"), {"tensor 't'", "shape must be an array"});
  write_file(file("f"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8, 9]}})", f32_bytes({1, 2}));
  expect_error(file("f"), {"tensor 't'", "[begin, end]"});
  write_file(file("g"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8], "x": 1}})", f32_bytes({1, 2}));
  expect_error(file("g"), {"tensor 't'", "unexpected field 'x'"});
  write_file(file("h"), R"({"t": {"dtype": 32, "shape": [2], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("h"), {"tensor 't'", "dtype must be a string"});
  write_file(file("i"), R"({"": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("i"), {"empty name"});
}

TEST_F(Safetensors, UnknownAndUnsupportedDtypes) {
  write_file(file("a"), R"({"t": {"dtype": "F33", "shape": [2], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("a"), {"tensor 't'", "unknown dtype 'F33'"});
  write_file(file("b"), R"({"t": {"dtype": "F16", "shape": [4], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("b"), {"tensor 't'", "F16 is not supported"});
}

TEST_F(Safetensors, OffsetsOutOfRangeOrBackwards) {
  write_file(file("a"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [4, 12]}})", f32_bytes({1, 2}));
  expect_error(file("a"), {"tensor 't'", "[4, 12]", "past the end of the data (8 bytes)"});
  write_file(file("b"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [8, 0]}})", f32_bytes({1, 2}));
  expect_error(file("b"), {"tensor 't'", "[8, 0]", "end before they begin"});
  write_file(file("c"), R"({"t": {"dtype": "F32", "shape": [2], "data_offsets": [0, 18446744073709551615]}})",
             f32_bytes({1, 2}));
  expect_error(file("c"), {"tensor 't'", "past the end of the data"});
}

TEST_F(Safetensors, ByteCountMustMatchShapeTimesDtypeSize) {
  write_file(file("a"), R"({"t": {"dtype": "F32", "shape": [3], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("a"), {"tensor 't'", "hold 8 bytes", "shape [3] of F32 needs 12"});
  write_file(file("b"), R"({"t": {"dtype": "F64", "shape": [2], "data_offsets": [0, 8]}})", f32_bytes({1, 2}));
  expect_error(file("b"), {"tensor 't'", "needs 16"});
  // A shape whose product overflows 64 bits must not wrap round to a small count.
  write_file(file("c"), R"({"t": {"dtype": "F32", "shape": [4294967296, 4294967296, 2], "data_offsets": [0, 8]}})",
             f32_bytes({1, 2}));
  expect_error(file("c"), {"tensor 't'", "too large"});
  write_file(file("d"), R"({"t": {"dtype": "F32", "shape": [4611686018427387904], "data_offsets": [0, 8]}})",
             f32_bytes({1, 2}));
  expect_error(file("d"), {"tensor 't'", "too large"});
}

TEST_F(Safetensors, TensorsMustTileTheDataExactly) {
  const std::string data = f32_bytes({1, 2, 3});
  write_file(file("overlap"),
             R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]},)"
             R"( "b": {"dtype": "F32", "shape": [2], "data_offsets": [4, 12]}})",
             data);
  expect_error(file("overlap"), {"tensor 'b'", "overlap those of 'a'"});
  write_file(file("gap"),
             R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},)"
             R"( "b": {"dtype": "F32", "shape": [1], "data_offsets": [8, 12]}})",
             data);
  expect_error(file("gap"), {"tensor 'b'", "[4, 8)", "unused"});
  write_file(file("tail"), R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})", data);
  expect_error(file("tail"), {"data section has 12 bytes", "only the first 8"});
  write_file(file("same"),
             R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]},)"
             R"( "b": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})",
             f32_bytes({1, 2}));
  expect_error(file("same"), {"overlap"});
}

TEST_F(Safetensors, MetadataMustBeAnObjectOfStrings) {
  write_file(file("a"), R"({"__metadata__": {"step": 3}})", "");
  expect_error(file("a"), {"__metadata__ 'step' must be a string"});
  write_file(file("b"), R"({"__metadata__": ["x"]})", "");
  expect_error(file("b"), {"__metadata__ must be an object"});
  write_file(file("c"), R"({"__metadata__": {"k": "v"}, "t": {"dtype": "F32", "shape": [0], "data_offsets": [0, 0]}})",
             "");
  EXPECT_EQ(nn::read_safetensors(file("c")).metadata().at("k"), "v");
}

TEST_F(Safetensors, EveryTruncationOfAValidFileIsRejectedCleanly) {
  // Cut a real file at every length: each prefix must throw, never read past its end (see ASan).
  const std::vector<float> w = {1, 2, 3, 4, 5, 6};
  nn::write_safetensors(file("m.safetensors"), {{"w", {2, 3}, w.data()}}, {{"k", "v"}});
  const std::vector<unsigned char> bytes = file_bytes(file("m.safetensors"));
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    write_raw(file("cut"), std::string(bytes.begin(), bytes.begin() + std::ptrdiff_t(n)));
    EXPECT_THROW(nn::read_safetensors(file("cut")), std::runtime_error) << "cut at " << n;
  }
  write_raw(file("cut"), std::string(bytes.begin(), bytes.end()));
  EXPECT_EQ(nn::read_safetensors(file("cut")).values("w"), (std::vector<double>{1, 2, 3, 4, 5, 6}));
}

// ---- atomic writes ----

TEST_F(Safetensors, AtomicFileReplacesOnlyOnCommit) {
  const std::string path = file("out.txt");
  io::write_file_atomically(path, "old contents");
  {
    io::AtomicFile out(path);
    out.write(std::string_view("new"));
    EXPECT_EQ(temporary_files(path), std::vector<std::string>{out.tmp_path()});
    EXPECT_EQ(file_bytes(path).size(), 12u);  // untouched until commit
    // destroyed without commit(), as when an exception unwinds past it
  }
  EXPECT_TRUE(temporary_files(path).empty());
  const std::vector<unsigned char> kept = file_bytes(path);
  EXPECT_EQ(std::string(kept.begin(), kept.end()), "old contents");

  io::write_file_atomically(path, "new contents");
  const std::vector<unsigned char> now = file_bytes(path);
  EXPECT_EQ(std::string(now.begin(), now.end()), "new contents");
  EXPECT_TRUE(temporary_files(path).empty());
}

TEST_F(Safetensors, TwoAtomicFilesForOnePathNeverMix) {
  // Two writers of one path at once (two threads, or two programs): each has a temporary file of
  // its own, both commit, and the file is one writer's complete bytes, the last to rename.
  const std::string path = file("shared.txt");
  const std::string a(3000000, 'a'), b(2000000, 'b');  // past the 1 MiB buffer: the writes interleave on disk
  io::AtomicFile first(path), second(path);
  EXPECT_NE(first.tmp_path(), second.tmp_path());
  for (std::size_t k = 0; k < 100; ++k) {
    first.write(std::string_view(a).substr(k * 30000, 30000));
    second.write(std::string_view(b).substr(k * 20000, 20000));
  }
  first.commit();
  second.commit();
  const std::vector<unsigned char> bytes = file_bytes(path);
  EXPECT_EQ(std::string(bytes.begin(), bytes.end()), b);
  EXPECT_TRUE(temporary_files(path).empty());
  EXPECT_EQ(fs::status(path).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read);
}

TEST_F(Safetensors, AtomicFileInAMissingDirectoryThrowsNamingIt) {
  const std::string path = file("no/such/dir/out.txt");
  try {
    io::write_file_atomically(path, "x");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// Limits the size of files this process may write, for one scope; a write past it fails (EFBIG)
// instead of raising SIGXFSZ.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &old_);
    old_handler_ = signal(SIGXFSZ, SIG_IGN);
    rlimit limit = old_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &old_);
    signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  sighandler_t old_handler_ = SIG_DFL;
};

TEST_F(Safetensors, AFailingWriteLeavesTheOldFileIntactAndNoTmp) {
  const std::string path = file("m.safetensors");
  const std::vector<float> old_values = {1, 2, 3};
  nn::write_safetensors(path, {{"w", {3}, old_values.data()}}, {{"version", "old"}});
  const std::vector<unsigned char> before = file_bytes(path);

  const std::vector<float> big(1 << 20, 0.5f);  // 4 MiB, past the limit below: the write itself fails
  {
    FileSizeLimit limit(64 * 1024);
    try {
      nn::write_safetensors(path, {{"w", {1 << 20}, big.data()}}, {{"version", "new"}});
      ADD_FAILURE() << "the write did not fail";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(file_bytes(path), before);
  EXPECT_TRUE(temporary_files(path).empty());
  const nn::SafetensorsFile f = nn::read_safetensors(path);
  EXPECT_EQ(f.metadata().at("version"), "old");
  EXPECT_EQ(f.values("w"), (std::vector<double>{1, 2, 3}));
}

}  // namespace
