#pragma once
// What selective attention receives from the senses (Sect. 8.2): visual clusters at vision
// events (vision::VisualCluster, from the stereo clustering of Sect. 6.5) and sound onsets and
// offsets with their pitch and direction.
#include <optional>
#include <vector>

#include "avsa/audio/audition.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/vision/stereo_clusters.hpp"

namespace avsa::attention {

/// A visual cluster (an object candidate) at a vision event.
using VisualObservation = vision::VisualCluster;

/// A sound onset or offset with its pitch and direction.
struct AuditoryObservation {
  robot::Timestamp t = 0.0;
  bool onset = true;   ///< false: offset
  double f0_hz = 0.0;  ///< 0 for a sound without pitch
  std::vector<int> harmonics;
  double azimuth_deg = 0.0;  ///< report-frame azimuth (positive right)
  double confidence = 1.0;
  bool broadband = false;  ///< a sound without pitch (noise, a clap): known by its direction
};

/// An audition event as an observation: the direction goes from the head frame to the report
/// frame with the head's yaw (`head_yaw_deg`, body yaw + neck pan, positive left).
AuditoryObservation fromAudioEvent(const audio::AudioEvent& e, const audio::PitchTrack& track,
                                   double head_yaw_deg);

}  // namespace avsa::attention
