// The safetensors reader and writer. Over 400 lines for a reason: the format is small, but every
// way a file can be damaged (header length, JSON, dtypes, shapes, offsets, overlaps, gaps) is a
// check with its own message naming the file and tensor, and they read best in one place.
#include "nn/safetensors.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "nn/io/atomic_file.hpp"

namespace nn {

namespace {

using json = nlohmann::json;

constexpr const char* kMetadataKey = "__metadata__";
constexpr std::size_t kLengthBytes = 8;

// The format's other dtypes: named apart from unknown ones so that the error says what is wrong.
const std::set<std::string>& unsupported_dtypes() {
  static const std::set<std::string> names = {"BOOL", "U8",   "I8",  "F8_E5M2", "F8_E4M3", "I16", "U16",
                                              "F16",  "BF16", "I32", "U32",     "I64",     "U64"};
  return names;
}

// Little-endian encoding by shifts, so the bytes are right whatever the host's byte order.
void store_u64(std::uint64_t u, unsigned char* p) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<unsigned char>(u >> (8 * k));
}
std::uint64_t load_u64(const unsigned char* p) {
  std::uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u |= std::uint64_t(p[k]) << (8 * k);
  return u;
}
void store_f32(float f, unsigned char* p) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int k = 0; k < 4; ++k) p[k] = static_cast<unsigned char>(u >> (8 * k));
}
float load_f32(const unsigned char* p) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= std::uint32_t(p[k]) << (8 * k);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
void store_f64(double d, unsigned char* p) {
  std::uint64_t u;
  std::memcpy(&u, &d, 8);
  store_u64(u, p);
}
double load_f64(const unsigned char* p) {
  const std::uint64_t u = load_u64(p);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

// The product of `shape`, or false when it overflows.
bool element_count(const std::vector<std::int64_t>& shape, std::uint64_t& count) {
  count = 1;
  for (std::int64_t d : shape)
    if (d == 0) {
      count = 0;
      return true;
    }
  for (std::int64_t d : shape) {
    if (count > std::numeric_limits<std::uint64_t>::max() / std::uint64_t(d)) return false;
    count *= std::uint64_t(d);
  }
  return true;
}

// ---- reading ----

[[noreturn]] void file_error(const std::string& path, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: {}", path, what));
}
[[noreturn]] void tensor_error(const std::string& path, const std::string& name, const std::string& what) {
  throw std::runtime_error(fmt::format("{}: tensor '{}': {}", path, name, what));
}

// The file, opened for reading, and its size; a missing file, a directory or a device is refused.
int open_for_reading(const std::string& path, std::size_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) file_error(path, fmt::format("cannot open: {}", std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    file_error(path, "cannot open: not a regular file");
  }
  size = static_cast<std::size_t>(st.st_size);
  return fd;
}

// The header as JSON. The parser keeps only the last of two equal keys, so duplicates are caught
// while parsing: one set of keys per object being read.
json parse_header(const std::string& path, const unsigned char* begin, const unsigned char* end) {
  std::vector<std::set<std::string>> open_objects;
  std::string duplicate;
  auto note_keys = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start)
      open_objects.emplace_back();
    else if (event == json::parse_event_t::object_end)
      open_objects.pop_back();
    else if (event == json::parse_event_t::key && !open_objects.back().insert(parsed.get<std::string>()).second &&
             duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  json header;
  try {
    header = json::parse(begin, end, note_keys);
  } catch (const json::exception& e) {
    file_error(path, fmt::format("the header is not valid JSON: {}", e.what()));
  }
  if (!duplicate.empty()) file_error(path, fmt::format("the header names '{}' twice", duplicate));
  if (!header.is_object()) file_error(path, "the header is not a JSON object");
  return header;
}

std::uint64_t unsigned_field(const std::string& path, const std::string& name, const json& value, const char* field) {
  if (!value.is_number_unsigned())
    tensor_error(path, name, fmt::format("{} must hold non-negative integers, found {}", field, value.dump()));
  return value.get<std::uint64_t>();
}

TensorInfo parse_entry(const std::string& path, const std::string& name, const json& entry, std::size_t data_size) {
  if (name.empty()) file_error(path, "the header has a tensor with an empty name");
  if (!entry.is_object()) tensor_error(path, name, fmt::format("the entry is not an object: {}", entry.dump()));
  for (const auto& [key, value] : entry.items())
    if (key != "dtype" && key != "shape" && key != "data_offsets")
      tensor_error(path, name, fmt::format("unexpected field '{}'", key));
  for (const char* field : {"dtype", "shape", "data_offsets"})
    if (!entry.contains(field)) tensor_error(path, name, fmt::format("the field '{}' is missing", field));

  TensorInfo info;
  info.name = name;
  const json& dtype = entry["dtype"];
  if (!dtype.is_string()) tensor_error(path, name, fmt::format("dtype must be a string, found {}", dtype.dump()));
  const std::string dtype_text = dtype.get<std::string>();
  if (dtype_text == "F32")
    info.dtype = DType::F32;
  else if (dtype_text == "F64")
    info.dtype = DType::F64;
  else if (unsupported_dtypes().count(dtype_text))
    tensor_error(path, name, fmt::format("dtype {} is not supported (only F32 and F64 are)", dtype_text));
  else
    tensor_error(path, name, fmt::format("unknown dtype '{}' (supported: F32, F64)", dtype_text));

  const json& shape = entry["shape"];
  if (!shape.is_array()) tensor_error(path, name, fmt::format("shape must be an array, found {}", shape.dump()));
  for (const json& d : shape) {
    const std::uint64_t dim = unsigned_field(path, name, d, "shape");
    if (dim > std::uint64_t(std::numeric_limits<std::int64_t>::max()))
      tensor_error(path, name, fmt::format("dimension {} is too large", dim));
    info.shape.push_back(static_cast<std::int64_t>(dim));
  }

  const json& offsets = entry["data_offsets"];
  if (!offsets.is_array() || offsets.size() != 2)
    tensor_error(path, name, fmt::format("data_offsets must be [begin, end], found {}", offsets.dump()));
  const std::uint64_t begin = unsigned_field(path, name, offsets[0], "data_offsets");
  const std::uint64_t end = unsigned_field(path, name, offsets[1], "data_offsets");
  if (end < begin) tensor_error(path, name, fmt::format("data_offsets [{}, {}] end before they begin", begin, end));
  if (end > data_size)
    tensor_error(path, name,
                 fmt::format("data_offsets [{}, {}] run past the end of the data ({} bytes)", begin, end, data_size));
  info.begin = static_cast<std::size_t>(begin);
  info.end = static_cast<std::size_t>(end);

  std::uint64_t count = 0;
  const std::uint64_t size = dtype_size(info.dtype);
  if (!element_count(info.shape, count) || count > std::numeric_limits<std::uint64_t>::max() / size)
    tensor_error(path, name, fmt::format("shape {} is too large", shape_text(info.shape)));
  if (end - begin != count * size)
    tensor_error(path, name,
                 fmt::format("data_offsets [{}, {}] hold {} bytes, but shape {} of {} needs {}", begin, end,
                             end - begin, shape_text(info.shape), dtype_text, count * size));
  return info;
}

std::map<std::string, std::string> parse_metadata(const std::string& path, const json& metadata) {
  if (!metadata.is_object())
    file_error(path, fmt::format("__metadata__ must be an object of strings, found {}", metadata.dump()));
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : metadata.items()) {
    if (!value.is_string())
      file_error(path, fmt::format("__metadata__ '{}' must be a string, found {}", key, value.dump()));
    out.emplace(key, value.get<std::string>());
  }
  return out;
}

// The tensors in data order; throws unless their byte ranges tile [0, data_size) exactly.
void check_tiling(const std::string& path, std::vector<TensorInfo>& tensors, std::size_t data_size) {
  std::stable_sort(tensors.begin(), tensors.end(), [](const TensorInfo& a, const TensorInfo& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::size_t covered = 0;
  for (std::size_t k = 0; k < tensors.size(); ++k) {
    const TensorInfo& t = tensors[k];
    if (t.begin < covered)
      tensor_error(path, t.name,
                   fmt::format("data_offsets [{}, {}] overlap those of '{}', which end at {}", t.begin, t.end,
                               tensors[k - 1].name, covered));
    if (t.begin > covered)
      tensor_error(path, t.name,
                   fmt::format("data_offsets [{}, {}] leave the bytes [{}, {}) of the data unused", t.begin, t.end,
                               covered, t.begin));
    covered = t.end;
  }
  if (covered != data_size)
    file_error(path, fmt::format("the data section has {} bytes, but the tensors cover only the first {}", data_size,
                                 covered));
}

// ---- writing ----

void check_view(const TensorView& t, std::set<std::string>& names, std::uint64_t& bytes) {
  if (t.name.empty()) throw std::invalid_argument("write_safetensors: a tensor has an empty name");
  if (t.name == kMetadataKey)
    throw std::invalid_argument("write_safetensors: the name '__metadata__' is reserved for the metadata");
  if (!names.insert(t.name).second)
    throw std::invalid_argument(fmt::format("write_safetensors: the tensor name '{}' appears twice", t.name));
  for (std::int64_t d : t.shape)
    if (d < 0)
      throw std::invalid_argument(fmt::format("write_safetensors: tensor '{}' has a negative dimension in shape {}",
                                              t.name, shape_text(t.shape)));
  std::uint64_t count = 0;
  const std::uint64_t size = dtype_size(t.dtype);
  if (!element_count(t.shape, count) || count > std::numeric_limits<std::uint64_t>::max() / size)
    throw std::invalid_argument(
        fmt::format("write_safetensors: tensor '{}' has a too large shape {}", t.name, shape_text(t.shape)));
  if (count > 0 && !t.f32 && !t.f64)
    throw std::invalid_argument(fmt::format("write_safetensors: tensor '{}' has no values", t.name));
  bytes = count * size;
}

// Streams one tensor's values, little-endian, through a bounded buffer.
void write_values(io::AtomicFile& out, const TensorView& t, std::size_t count) {
  constexpr std::size_t kChunk = 1 << 14;  // values per write
  const std::size_t size = dtype_size(t.dtype);
  std::vector<unsigned char> chunk(kChunk * size);
  for (std::size_t first = 0; first < count; first += kChunk) {
    const std::size_t n = std::min(kChunk, count - first);
    for (std::size_t k = 0; k < n; ++k) {
      if (t.dtype == DType::F32)
        store_f32(t.f32[first + k], &chunk[k * size]);
      else
        store_f64(t.f64[first + k], &chunk[k * size]);
    }
    out.write(chunk.data(), n * size);
  }
}

}  // namespace

const char* dtype_name(DType dtype) { return dtype == DType::F32 ? "F32" : "F64"; }
std::size_t dtype_size(DType dtype) { return dtype == DType::F32 ? 4 : 8; }
std::string shape_text(const std::vector<std::int64_t>& shape) { return fmt::format("[{}]", fmt::join(shape, ", ")); }

TensorView::TensorView(std::string name_, std::vector<std::int64_t> shape_, const float* values)
    : name(std::move(name_)), shape(std::move(shape_)), dtype(DType::F32), f32(values) {}
TensorView::TensorView(std::string name_, std::vector<std::int64_t> shape_, const double* values)
    : name(std::move(name_)), shape(std::move(shape_)), dtype(DType::F64), f64(values) {}

const TensorInfo* SafetensorsFile::find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &tensors_[it->second];
}

const TensorInfo& SafetensorsFile::at(const std::string& name) const {
  const TensorInfo* t = find(name);
  if (!t) throw std::runtime_error(fmt::format("{}: no tensor named '{}'", path_, name));
  return *t;
}

SafetensorsFile::SafetensorsFile(SafetensorsFile&& other) noexcept { *this = std::move(other); }

SafetensorsFile& SafetensorsFile::operator=(SafetensorsFile&& other) noexcept {
  if (this == &other) return *this;
  if (fd_ >= 0) ::close(fd_);
  path_ = std::move(other.path_);
  fd_ = std::exchange(other.fd_, -1);
  data_start_ = other.data_start_;
  tensors_ = std::move(other.tensors_);
  index_ = std::move(other.index_);
  metadata_ = std::move(other.metadata_);
  return *this;
}

SafetensorsFile::~SafetensorsFile() {
  if (fd_ >= 0) ::close(fd_);
}

void SafetensorsFile::read_bytes(std::size_t offset, std::size_t size, unsigned char* out) const {
  while (size > 0) {
    const ssize_t n = ::pread(fd_, out, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) file_error(path_, fmt::format("read error at byte {}: {}", offset, std::strerror(errno)));
    // Only a file truncated in place since it was opened ends early (ours are replaced by rename).
    if (n == 0) file_error(path_, fmt::format("the file was cut short while being read (no byte {})", offset));
    offset += static_cast<std::size_t>(n);
    size -= static_cast<std::size_t>(n);
    out += n;
  }
}

template <typename F>
void SafetensorsFile::for_each_chunk(const TensorInfo& t, F use) const {
  constexpr std::size_t kChunk = 1 << 14;  // values per read: a bounded buffer, whatever the tensor
  const std::size_t size = dtype_size(t.dtype);
  const std::size_t count = t.count();
  std::vector<unsigned char> bytes(std::min(kChunk, count) * size);
  std::vector<double> values(std::min(kChunk, count));
  for (std::size_t first = 0; first < count; first += kChunk) {
    const std::size_t n = std::min(kChunk, count - first);
    read_bytes(data_start_ + t.begin + first * size, n * size, bytes.data());
    for (std::size_t k = 0; k < n; ++k)
      values[k] = t.dtype == DType::F32 ? double(load_f32(&bytes[4 * k])) : load_f64(&bytes[8 * k]);
    use(first, values.data(), n);
  }
}

std::vector<double> SafetensorsFile::values(const std::string& name) const {
  std::vector<double> out(at(name).count());
  copy_values(name, out.data(), out.size());
  return out;
}

void SafetensorsFile::copy_values(const std::string& name, double* out, std::size_t count) const {
  const TensorInfo& t = at(name);
  if (count != t.count())
    throw std::invalid_argument(
        fmt::format("{}: tensor '{}' holds {} values, not the {} asked for", path_, name, t.count(), count));
  for_each_chunk(t, [&](std::size_t first, const double* v, std::size_t n) { std::copy(v, v + n, out + first); });
}

void SafetensorsFile::copy_values(const std::string& name, float* out, std::size_t count) const {
  const TensorInfo& t = at(name);
  if (count != t.count())
    throw std::invalid_argument(
        fmt::format("{}: tensor '{}' holds {} values, not the {} asked for", path_, name, t.count(), count));
  for_each_chunk(t, [&](std::size_t first, const double* v, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      // Rounding a finite double beyond float's range is undefined behaviour, not infinity.
      if (std::isfinite(v[k]) && std::abs(v[k]) > double(std::numeric_limits<float>::max()))
        throw std::runtime_error(
            fmt::format("{}: tensor '{}': value {} at index {} does not fit in float", path_, name, v[k], first + k));
      out[first + k] = static_cast<float>(v[k]);  // exact for F32 values
    }
  });
}

bool SafetensorsFile::finite_as(const std::string& name, DType precision) const {
  const double limit =
      precision == DType::F32 ? double(std::numeric_limits<float>::max()) : std::numeric_limits<double>::max();
  bool finite = true;
  for_each_chunk(at(name), [&](std::size_t, const double* v, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) finite = finite && std::abs(v[k]) <= limit;  // false for NaN
  });
  return finite;
}

SafetensorsFile read_safetensors(const std::string& path) {
  SafetensorsFile file;
  file.path_ = path;
  std::size_t file_size = 0;
  file.fd_ = open_for_reading(path, file_size);
  if (file_size < kLengthBytes)
    file_error(path, fmt::format("truncated: {} bytes, fewer than the 8 of the header length", file_size));
  unsigned char length[kLengthBytes];
  file.read_bytes(0, kLengthBytes, length);
  const std::uint64_t header_length = load_u64(length);
  if (header_length > file_size - kLengthBytes)
    file_error(path, fmt::format("the header length {} runs past the end of the file ({} bytes after the length)",
                                 header_length, file_size - kLengthBytes));
  file.data_start_ = kLengthBytes + static_cast<std::size_t>(header_length);
  const std::size_t data_size = file_size - file.data_start_;

  std::vector<unsigned char> header_bytes(static_cast<std::size_t>(header_length));
  file.read_bytes(kLengthBytes, header_bytes.size(), header_bytes.data());
  const json header = parse_header(path, header_bytes.data(), header_bytes.data() + header_bytes.size());
  for (const auto& [name, entry] : header.items()) {
    if (name == kMetadataKey)
      file.metadata_ = parse_metadata(path, entry);
    else
      file.tensors_.push_back(parse_entry(path, name, entry, data_size));
  }
  check_tiling(path, file.tensors_, data_size);
  for (std::size_t k = 0; k < file.tensors_.size(); ++k) file.index_.emplace(file.tensors_[k].name, k);
  return file;
}

void write_safetensors(const std::string& path, const std::vector<TensorView>& tensors,
                       const std::map<std::string, std::string>& metadata) {
  json header = json::object();
  std::set<std::string> names;
  std::uint64_t offset = 0;
  for (const TensorView& t : tensors) {
    std::uint64_t bytes = 0;
    check_view(t, names, bytes);
    header[t.name] = {{"dtype", dtype_name(t.dtype)}, {"shape", t.shape}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!metadata.empty()) header[kMetadataKey] = metadata;

  std::string text;
  try {
    text = header.dump();
  } catch (const json::exception& e) {  // a name or value that is not valid UTF-8
    throw std::invalid_argument(fmt::format("write_safetensors: {}: {}", path, e.what()));
  }
  // Spaces pad the header so that the data starts 8-byte aligned, as the reference writer does.
  text.append((8 - text.size() % 8) % 8, ' ');
  unsigned char length[kLengthBytes];
  store_u64(text.size(), length);

  io::AtomicFile out(path);
  out.write(length, kLengthBytes);
  out.write(text);
  for (const TensorView& t : tensors) {
    std::uint64_t count = 0;
    element_count(t.shape, count);
    write_values(out, t, static_cast<std::size_t>(count));
  }
  out.commit();
}

}  // namespace nn
