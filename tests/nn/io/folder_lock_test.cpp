// FolderLock: one holder a folder, named to the next; released with its object. And the removal of
// the temporary files a killed writer leaves.
#include "nn/io/folder_lock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <string>

#include "tests/expect_error.hpp"
#include "tests/temp_folder.hpp"

namespace {

using FolderLockTest = TempFolder;

TEST_F(FolderLockTest, ASecondHolderIsRefusedNamingTheFirst) {
  std::optional<io::FolderLock> first(std::in_place, dir_.string(), "motion-wae train");
  // flock belongs to an open file, so a second open in this process conflicts as another process would.
  expect_error([&] { io::FolderLock second(dir_.string(), "motion-wae train"); },
               {dir_.string(), "another process", "motion-wae train, pid " + std::to_string(::getpid())});
  first.reset();
  io::FolderLock again(dir_.string(), "motion-wae train");  // released with its object
}

TEST_F(FolderLockTest, AFolderThatCannotBeWrittenIsNamed) {
  expect_error([&] { io::FolderLock lock(path("absent"), "motion-wae train"); },
               {path("absent"), "cannot write into this folder"});
}

TEST_F(FolderLockTest, AbandonedTemporaryFilesAreRemovedAndNothingElse) {
  for (const char* name :
       {"last.safetensors.Ab12Cd.tmp", "previous.safetensors.linked.tmp", "last.safetensors", "notes.tmp",
        "last.safetensors.Ab12C.tmp", "other.csv.Ab12Cd.tmp", "xlast.safetensors.Ab12Cd.tmp"})
    write(name, "bytes");
  std::filesystem::create_directory(path("last.safetensors.Zz12Cd.tmp"));
  std::vector<std::string> removed =
      io::remove_abandoned_temporary_files(dir_.string(), {"last.safetensors", "previous.safetensors"});
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"last.safetensors.Ab12Cd.tmp", "previous.safetensors.linked.tmp"}));
  for (const char* kept : {"last.safetensors", "notes.tmp", "last.safetensors.Ab12C.tmp", "other.csv.Ab12Cd.tmp",
                           "xlast.safetensors.Ab12Cd.tmp", "last.safetensors.Zz12Cd.tmp"})
    EXPECT_TRUE(std::filesystem::exists(path(kept))) << kept;
}

}  // namespace
