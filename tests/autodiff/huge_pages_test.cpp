// resize_streamed: a resize, plus the advice that the kernel back a large fresh block with huge
// pages, which /proc/self/smaps shows as the "hg" flag of the block's mapping.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "autodiff/huge_pages.hpp"

namespace {

// The VmFlags of the mapping that holds `address`, or "" when none does.
std::string vm_flags_at(const void* address) {
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> begin >> dash >> end && dash == '-') {
      inside = begin <= a && a < end;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line.substr(8);
    }
  }
  return "";
}

bool has_flag(const std::string& flags, const std::string& flag) {
  std::istringstream in(flags);
  for (std::string f; in >> f;)
    if (f == flag) return true;
  return false;
}

TEST(ResizeStreamed, ResizesLikeResize) {
  ad::Tensor<float> t(2, 3);
  ad::resize_streamed(t, 5, 7);
  EXPECT_EQ(t.rows(), 5);
  EXPECT_EQ(t.cols(), 7);
  ad::resize_streamed(t, 0, 7);
  EXPECT_EQ(t.size(), 0);
}

TEST(ResizeStreamed, AdvisesHugePagesForALargeFreshBlock) {
  if (!std::filesystem::exists("/sys/kernel/mm/transparent_hugepage/enabled"))
    GTEST_SKIP() << "this kernel has no transparent huge pages";
  ad::Tensor<float> t;
  ad::resize_streamed(t, 3000, 1000);  // 12 MB: whole 2 MiB pages inside it
  const float* middle = t.data() + t.size() / 2;
  EXPECT_TRUE(has_flag(vm_flags_at(middle), "hg")) << "VmFlags:" << vm_flags_at(middle);
  t.setZero();  // the block is usable as any other
  EXPECT_EQ(t.sum(), 0.0f);
}

}  // namespace
