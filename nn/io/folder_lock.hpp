#pragma once
// FolderLock: one writer a folder at a time, so that two training runs given one --out do not
// overwrite each other's checkpoints and log.
//
//   io::FolderLock lock(out, "train");   // throws if another process holds out/.lock
//   ...                                  // write into `out`; the lock goes with the object
//
// The lock is an flock(2) on the file <folder>/.lock, which holds the holder's pid and name for
// the message a second writer gets. The kernel releases an flock when its process ends, however
// it ends (SIGKILL, a crash), so a lock file left behind never blocks the next run: only a living
// process holds the lock. (flock is advisory: it stops only writers that take it too.)

#include <string>
#include <vector>

namespace io {

class FolderLock {
 public:
  // Takes the lock of `folder` (which must exist) for `holder` ("train"). Throws
  // std::runtime_error naming the folder when it cannot be written into, or when another process
  // holds the lock, naming that process as its lock file does.
  FolderLock(const std::string& folder, const std::string& holder);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Removes the temporary files that AtomicFile writers of the files `names` left in `folder`
// (<name>.XXXXXX.tmp), as a process killed while writing does; returns their names. Only the
// folder's lock holder may call it (another writer's temporary file is still being written), and
// only for the files it writes: other programs' files in the folder are left alone.
std::vector<std::string> remove_abandoned_temporary_files(const std::string& folder,
                                                          const std::vector<std::string>& names);

}  // namespace io
