#pragma once
// The photograph that tests and benches use as real image content.
#include <filesystem>

namespace avsa::testing {

/// Debian's matplotlib-data ships this photograph (not one of OpenCV's sample images, which
/// stay an independent check).
inline const std::filesystem::path kPhotograph =
    "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";

}  // namespace avsa::testing
