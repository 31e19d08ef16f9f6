#pragma once
// The reflections of one source in the shoebox room, for the two outside receivers (private to
// avsa_sim; docs/acoustics.md, "Room").
//
// The response from the source to each receiver is the Allen and Berkley image sources up to the
// room's order, each with its walls' and the air's octave-band gains, placed with a 32-tap
// windowed sinc, and, optionally, a noise tail that continues their decay. The octave bands are
// joined by complementary cos^2 crossovers on a log-frequency axis (they sum to one, so equal
// band gains are an exact, flat reflection). The source's dry signal is convolved with the
// response by uniformly partitioned overlap-save in blocks of kBlock samples on the sample clock:
// block k's output needs the input before block k only, apart from the response's first block,
// which is convolved directly, so the samples do not depend on how the rendering is cut.
//
// The image sources are recomputed, at a block's start, when the source or a receiver has moved
// by RoomConfig::update_distance_m since they were last computed, and the two responses
// cross-fade over that block. The tail is computed once, from the first geometry: a diffuse
// field's tail does not depend on where the source and the receiver are.
#include <array>
#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "avsa/robot/sphere_head.hpp"
#include "avsa/sim/acoustics.hpp"

namespace avsa::sim {

/// Where the reflections are heard, at one instant.
struct ReverbGeometry {
  Eigen::Vector3d source = Eigen::Vector3d::Zero();
  /// The head centre (sphere head) or the two external microphones (free field).
  std::array<Eigen::Vector3d, 2> receivers{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// Unit vectors toward the external microphones (sphere head only).
  std::array<Eigen::Vector3d, 2> ears{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  /// The source's radiation: each image's band gains times its pattern for the direction the
  /// sound left the source in (the image's direction to the receiver, mirrored back).
  Directivity directivity;
};

class RoomReverb {
 public:
  static constexpr int kBlock = 256;

  /// `head`: the sphere for the reflections' head shadow, or null in free field. `stream`
  /// selects the tail noise's random stream of cfg.seed.
  RoomReverb(const AcousticConfig& cfg, const robot::SphereHead* head, std::uint64_t stream,
             const ReverbGeometry& initial);
  ~RoomReverb();
  RoomReverb(RoomReverb&&) noexcept;
  RoomReverb& operator=(RoomReverb&&) noexcept;

  /// Starts output block k (samples k kBlock ..): every input sample before it has been pushed.
  void beginBlock(std::int64_t k, const ReverbGeometry& g);
  /// The source's next `len` dry samples (within the current block).
  void push(const float* x, std::size_t len);
  /// The current block's reflections at receiver `side`, kBlock samples; complete up to the
  /// samples pushed so far.
  [[nodiscard]] const float* output(int side) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace avsa::sim
