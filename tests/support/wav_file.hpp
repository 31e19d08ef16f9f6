#pragma once
// A mono float WAV written for a test, in this process's scratch folder.
#include <sndfile.h>

#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace avsa::test {

inline std::string writeMonoWav(const std::string& name, const std::vector<float>& samples,
                                int rate) {
  const auto path = (processTempDir("avsa_wav") / name).string();
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  sf_writef_float(f, samples.data(), static_cast<sf_count_t>(samples.size()));
  sf_close(f);
  return path;
}

}  // namespace avsa::test
