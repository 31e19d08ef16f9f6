#pragma once
// Sect. 7's peaks: the local maxima of the external pair's power spectrum above the spectral
// floor, interpolated on both channels (Eq. 14 to 16, with the corrections of
// docs/audition.md).
#include <complex>
#include <vector>

#include "avsa/audio/audition.hpp"

namespace avsa::audio {

/// The local maxima of the external pair's power p (after cancellation) up to
/// max_harmonic_hz that stand peak_snr_db over the spectral floor and are not ignored,
/// interpolated on both channels (Eq. 14 to 16). `power_db`, when given, receives the
/// spectrogram's dB spectrum.
std::vector<Peak> extractPeaks(const std::vector<std::complex<float>>& left_spectrum,
                               const std::vector<std::complex<float>>& right_spectrum,
                               const std::vector<double>& p, const std::vector<bool>& ignore,
                               const AuditionParameters& params, std::vector<float>* power_db);

}  // namespace avsa::audio
