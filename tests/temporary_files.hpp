#pragma once
// temporary_files(path): the temporary files io::AtomicFile has left next to `path`
// (`path`.XXXXXX.tmp). A writer that has committed or given up leaves none.

#include <filesystem>
#include <string>
#include <vector>

inline std::vector<std::string> temporary_files(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string prefix = p.filename().string() + ".", suffix = ".tmp";
  std::vector<std::string> found;
  if (!fs::is_directory(dir)) return found;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.size() > prefix.size() + suffix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      found.push_back(e.path().string());
  }
  return found;
}
