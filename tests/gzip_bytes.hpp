#pragma once
// gzip_bytes(text): `text` compressed into one gzip member by zlib itself, so that the readers are
// tested against the real format rather than against themselves. Link ZLIB::ZLIB.

#include <zlib.h>

#include <stdexcept>
#include <string>
#include <string_view>

inline std::string gzip_bytes(std::string_view text) {
  z_stream z{};
  // 16 + MAX_WBITS: write a gzip wrapper; 8: zlib's default memory level.
  if (deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("deflateInit2 failed");
  std::string out(deflateBound(&z, static_cast<uLong>(text.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error("deflate did not finish");
  return out;
}
