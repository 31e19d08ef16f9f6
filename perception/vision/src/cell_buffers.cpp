#include "cell_buffers.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>

#include "avsa/common/error.hpp"

namespace avsa::vision {

void* allocBuffer(std::size_t bytes) {
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  const std::size_t align = bytes >= kHuge ? kHuge : 64;
  const std::size_t rounded = (std::max<std::size_t>(bytes, 1) + align - 1) / align * align;
  void* p = std::aligned_alloc(align, rounded);
  if (p == nullptr) throw Error("vision: out of memory for the cell model's buffers");
  if (align == kHuge) ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: may be ignored
  return p;
}

ComplexBuffer allocComplex(std::size_t n) {
  return ComplexBuffer(static_cast<fftwf_complex*>(allocBuffer(sizeof(fftwf_complex) * n)));
}

std::vector<cv::Mat> mapsInOneBlock(std::size_t count, int rows, int cols,
                                    std::vector<FloatBlock>& owner) {
  // Each map starts on a 64-byte boundary.
  const std::size_t per = (static_cast<std::size_t>(rows * cols) + 15) / 16 * 16;
  owner.emplace_back(static_cast<float*>(allocBuffer(per * count * sizeof(float))));
  std::vector<cv::Mat> maps;
  for (std::size_t i = 0; i < count; ++i)
    maps.emplace_back(rows, cols, CV_32F, owner.back().get() + i * per);
  return maps;
}

}  // namespace avsa::vision
