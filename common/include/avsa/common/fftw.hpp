#pragma once
// FFTW for every avsa library: plans and buffers as RAII handles, and the one lock around the
// planner. FFTW executes plans from any thread, but making and destroying them touch its
// planner's shared state, so every plan is made and destroyed under plannerMutex() (the
// single-precision planner is also switched to its thread-safe mode once).
#include <fftw3.h>

#include <cstddef>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <type_traits>

#include "avsa/common/error.hpp"

namespace avsa::fftw {

/// The lock held while any plan is made or destroyed.
std::mutex& plannerMutex();

struct FloatPlanDestroy {
  void operator()(fftwf_plan_s* p) const {
    const std::lock_guard<std::mutex> lock(plannerMutex());
    fftwf_destroy_plan(p);
  }
};
struct DoublePlanDestroy {
  void operator()(fftw_plan_s* p) const {
    const std::lock_guard<std::mutex> lock(plannerMutex());
    fftw_destroy_plan(p);
  }
};
/// A single-precision plan (fftwf_plan), destroyed under the planner's lock.
using FloatPlan = std::unique_ptr<fftwf_plan_s, FloatPlanDestroy>;
/// A double-precision plan (fftw_plan), destroyed under the planner's lock.
using DoublePlan = std::unique_ptr<fftw_plan_s, DoublePlanDestroy>;

/// Makes a plan under the planner's lock: `make` calls one fftwf_plan_* function. Throws
/// avsa::Error "`what`: cannot plan ..." when FFTW returns none.
template <typename Make>
FloatPlan planFloat(const std::string& what, Make&& make) {
  const std::lock_guard<std::mutex> lock(plannerMutex());
  FloatPlan plan(make());
  if (!plan) throw Error(what + ": FFTW returned no plan");
  return plan;
}
/// The same for a fftw_plan_* function (double precision).
template <typename Make>
DoublePlan planDouble(const std::string& what, Make&& make) {
  const std::lock_guard<std::mutex> lock(plannerMutex());
  DoublePlan plan(make());
  if (!plan) throw Error(what + ": FFTW returned no plan");
  return plan;
}

struct FloatFree {
  void operator()(void* p) const { fftwf_free(p); }
};
struct DoubleFree {
  void operator()(void* p) const { fftw_free(p); }
};
/// Memory from fftwf_malloc / fftw_malloc (SIMD-aligned).
template <typename T>
using FloatBuffer = std::unique_ptr<T, FloatFree>;
template <typename T>
using DoubleBuffer = std::unique_ptr<T, DoubleFree>;

/// n zeroed values of a trivially copyable T (a float, a complex value) from `allocate`.
template <typename T, void* (*allocate)(std::size_t), typename Free>
std::unique_ptr<T, Free> allocateZeroed(std::size_t n) {
  static_assert(std::is_trivially_copyable_v<T>);
  auto* p = static_cast<T*>(allocate(sizeof(T) * (n > 0 ? n : 1)));
  if (p == nullptr) throw std::bad_alloc();
  std::memset(static_cast<void*>(p), 0, sizeof(T) * n);
  return std::unique_ptr<T, Free>(p);
}
/// n zeroed values from fftwf_malloc.
template <typename T>
FloatBuffer<T> allocateFloat(std::size_t n) {
  return allocateZeroed<T, fftwf_malloc, FloatFree>(n);
}
/// n zeroed values from fftw_malloc.
template <typename T>
DoubleBuffer<T> allocateDouble(std::size_t n) {
  return allocateZeroed<T, fftw_malloc, DoubleFree>(n);
}

}  // namespace avsa::fftw
