#pragma once
// AtomicFile: writes a file so that a crash, a full disk or an exception never leaves it half-written.
//
//   io::AtomicFile out("model.safetensors");   // the bytes go to model.safetensors.Ab12Cd.tmp
//   out.write(header.data(), header.size());
//   out.write(data.data(), data.size());
//   out.commit();                              // flush, fsync, rename over model.safetensors
//
// Until commit() returns, `path` keeps its old contents (or stays absent): rename() replaces a
// file in one step, and the fsync before it makes sure the new bytes are on disk before the name
// points at them. The temporary file's name is `path`.XXXXXX.tmp with six characters no other
// file there has, so two AtomicFiles for one path (two threads or programs) never write into each
// other's bytes: each commit installs one complete file, and the last rename wins. An AtomicFile
// destroyed without commit() (an exception on the way) removes its temporary file. Every failure
// throws std::runtime_error naming the file and the system's reason.
//
// A fault to test with: MWAE_KILL_DURING_WRITE=NAME:N in the environment kills the process
// (SIGKILL, as a crash or the OOM killer would) in the N-th commit of a file whose name ends in
// NAME, with half of what its buffer holds written and no rename (writes of 1 MiB or more reach the
// file at once, so a large file may be mostly written), so that tests can stop a writer mid-file at a
// moment of their choosing rather than by a lucky timer.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace io {

class AtomicFile {
 public:
  // Creates a new temporary file `path`.XXXXXX.tmp (mode 0644) for writing.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Appends bytes (buffered). After a failed write the file is abandoned: only the destructor remains.
  void write(const void* data, std::size_t size);
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }

  // Flushes, fsyncs and closes the temporary file, then renames it over `path`.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& tmp_path() const { return tmp_path_; }

 private:
  void flush_buffer();
  void write_fully(const char* data, std::size_t size);
  [[noreturn]] void fail(const std::string& what);
  void discard() noexcept;

  std::string path_;
  std::string tmp_path_;
  int fd_ = -1;
  bool done_ = false;  // committed, or failed and discarded
  std::vector<char> buffer_;
};

// The whole of `contents`, written atomically to `path`.
void write_file_atomically(const std::string& path, std::string_view contents);

}  // namespace io
