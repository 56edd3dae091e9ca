#include "nn/io/gzip_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "nn/io/read_file.hpp"

namespace io {

namespace {

// Ends the zlib stream on every way out, the exceptions included.
struct Inflater {
  z_stream z{};
  Inflater() {
    // 16 + MAX_WBITS: a gzip wrapper (not zlib's own, not raw deflate), the largest window.
    if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw std::runtime_error("zlib: cannot start a decompression");
  }
  ~Inflater() { inflateEnd(&z); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;
};

bool starts_a_member(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

}  // namespace

std::string gunzip(std::string_view compressed, const std::string& source) {
  if (!starts_a_member(compressed))
    throw std::runtime_error(fmt::format("{}: not a gzip file (it does not start with the bytes 1f 8b)", source));
  Inflater inflater;
  z_stream& z = inflater.z;
  std::string out;
  out.reserve(compressed.size() * 4);  // a hint: motion text compresses about 4:1
  std::size_t used = 0;                // bytes of `compressed` consumed
  char chunk[1 << 16];
  while (true) {
    // zlib counts in uInt; feed at most that much at a time.
    const std::size_t left = compressed.size() - used;
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(compressed.data() + used));
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(left, std::numeric_limits<uInt>::max()));
    const uInt given = z.avail_in;
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    const int status = inflate(&z, Z_NO_FLUSH);
    used += given - z.avail_in;
    out.append(chunk, sizeof chunk - z.avail_out);
    if (status == Z_STREAM_END) {
      const std::string_view rest = compressed.substr(used);
      if (rest.empty()) return out;
      if (!starts_a_member(rest))
        throw std::runtime_error(fmt::format("{}: {} bytes after the end of the gzip data", source, rest.size()));
      if (inflateReset(&z) != Z_OK) throw std::runtime_error(fmt::format("{}: zlib cannot read on", source));
      continue;
    }
    if (status == Z_DATA_ERROR || status == Z_NEED_DICT)
      throw std::runtime_error(fmt::format("{}: corrupt gzip data after {} bytes of text: {}", source, out.size(),
                                           z.msg != nullptr ? z.msg : "invalid data"));
    if (status == Z_MEM_ERROR) throw std::runtime_error(fmt::format("{}: out of memory while decompressing", source));
    if (status != Z_OK && status != Z_BUF_ERROR)
      throw std::runtime_error(fmt::format("{}: zlib error {} while decompressing", source, status));
    // Every input byte taken and room left for output, yet the member has not ended: the data stops
    // before its end.
    if (used == compressed.size() && z.avail_out != 0)
      throw std::runtime_error(
          fmt::format("{}: the gzip data is cut short (the file ends after {} compressed bytes, {} bytes of text)",
                      source, compressed.size(), out.size()));
  }
}

std::string read_gzip_file(const std::string& path) { return gunzip(read_file(path), path); }

}  // namespace io
