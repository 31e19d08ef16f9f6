#pragma once
// Memory for the cell model's buffers (some 300 MB at 640 x 480), private to avsa_vision.
#include <fftw3.h>

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

namespace avsa::vision {

struct FreeBuffer {
  void operator()(void* p) const { std::free(p); }
};
using ComplexBuffer = std::unique_ptr<fftwf_complex, FreeBuffer>;
using FloatBlock = std::unique_ptr<float, FreeBuffer>;

/// Blocks of 2 MiB or more are 2 MiB aligned and advised as transparent huge pages, so that
/// touching them the first time costs one page fault per 2 MiB rather than per 4 KiB (the first
/// frame's cost: docs/vision.md, "Cost"); smaller ones are 64-byte aligned (FFTW's SIMD needs
/// 32). Throws avsa::Error when the memory is not there.
void* allocBuffer(std::size_t bytes);
/// n complex values.
ComplexBuffer allocComplex(std::size_t n);
/// `count` maps of rows x cols floats in one block, which `owner` keeps; each map starts on a
/// 64-byte boundary.
std::vector<cv::Mat> mapsInOneBlock(std::size_t count, int rows, int cols,
                                    std::vector<FloatBlock>& owner);

}  // namespace avsa::vision
