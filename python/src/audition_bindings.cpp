// The audition (Sect. 7) in Python: avsa.Audition on (n, 4) float32 blocks, and analyse_wav.
#include "bindings.hpp"

#include <pybind11/stl.h>

#include "avsa/audio/audition.hpp"
#include "avsa/common/error.hpp"
#include "avsa/experiment/wav_analysis.hpp"

namespace avsa::python {
namespace {

audio::AuditionParameters auditionParameters(const py::kwargs& kw) {
  audio::AuditionParameters p;
  ParameterSetter<audio::AuditionParameters> s{"Audition", p, kw, {}};
  s.field("fft_size", &audio::AuditionParameters::fft_size);
  s.field("hop", &audio::AuditionParameters::hop);
  s.field("speed_of_sound", &audio::AuditionParameters::speed_of_sound);
  s.field("mic_spacing", &audio::AuditionParameters::mic_spacing);
  s.field("head_radius", &audio::AuditionParameters::head_radius);
  s.field("peak_snr_db", &audio::AuditionParameters::peak_snr_db);
  s.field("min_f0_hz", &audio::AuditionParameters::min_f0_hz);
  s.field("max_f0_hz", &audio::AuditionParameters::max_f0_hz);
  s.field("max_harmonic_hz", &audio::AuditionParameters::max_harmonic_hz);
  s.field("harmonic_tolerance", &audio::AuditionParameters::harmonic_tolerance);
  s.field("min_harmonics", &audio::AuditionParameters::min_harmonics);
  s.field("noise_cancellation", &audio::AuditionParameters::noise_cancellation);
  s.field("nlms_step", &audio::AuditionParameters::nlms_step);
  s.field("burst_heuristic", &audio::AuditionParameters::burst_heuristic);
  s.field("burst_internal_excess_db", &audio::AuditionParameters::burst_internal_excess_db);
  s.field("burst_strong_db", &audio::AuditionParameters::burst_strong_db);
  s.field("quiet_floor_dbfs", &audio::AuditionParameters::quiet_floor_dbfs);
  s.field("burst_adjacent_subbands", &audio::AuditionParameters::burst_adjacent_subbands);
  s.field("track_gap_s", &audio::AuditionParameters::track_gap_s);
  s.field("track_hold_s", &audio::AuditionParameters::track_hold_s);
  s.field("broadband", &audio::AuditionParameters::broadband);
  s.field("broadband_min_hz", &audio::AuditionParameters::broadband_min_hz);
  s.field("broadband_max_hz", &audio::AuditionParameters::broadband_max_hz);
  s.field("broadband_active_db", &audio::AuditionParameters::broadband_active_db);
  s.field("broadband_learn_s", &audio::AuditionParameters::broadband_learn_s);
  s.field("broadband_gap_s", &audio::AuditionParameters::broadband_gap_s);
  s.field("min_track_s", &audio::AuditionParameters::min_track_s);
  s.known.emplace_back("head");
  if (kw.contains("head")) {
    const std::string h = py::str(kw["head"]);
    if (h == "sphere") {
      p.head = audio::HeadGeometry::kSphere;
    } else if (h == "none") {
      p.head = audio::HeadGeometry::kNone;
    } else {
      throw py::value_error("Audition(head='" + h + "'): expected 'sphere' or 'none'");
    }
  }
  s.finish();
  p.validate();
  return p;
}

/// The audition with a running sample clock, fed from (n, 4) float32 arrays.
class PyAudition {
 public:
  explicit PyAudition(const py::kwargs& kw) : audition_(auditionParameters(kw)) {}

  py::tuple feed(const py::handle& block, bool motors_active, std::optional<double> head_yaw_deg) {
    if (!py::isinstance<py::array>(block)) badArgument("block", "an (n, 4) float32 array", block);
    const auto a = py::reinterpret_borrow<py::array>(block);
    if (!a.dtype().is(py::dtype::of<float>()) || a.ndim() != 2 || a.shape(1) != 4)
      badArgument("block", "an (n, 4) float32 array", block);
    const auto c = py::array_t<float, py::array::c_style>::ensure(a);
    robot::AudioBlock b;
    b.first_sample = next_sample_;
    const auto n = static_cast<std::size_t>(c.shape(0));
    const float* d = c.data();
    for (std::size_t ch = 0; ch < 4; ++ch) {
      b.channels[ch].resize(n);
      for (std::size_t i = 0; i < n; ++i) b.channels[ch][i] = d[4 * i + ch];
    }
    std::vector<audio::AnalysisFrame> frames;
    std::vector<audio::AudioEvent> events;
    {
      py::gil_scoped_release release;
      frames = audition_.feed(b, motors_active, head_yaw_deg);
      events = audition_.takeEvents();
    }
    next_sample_ += static_cast<std::int64_t>(n);
    return py::make_tuple(py::cast(std::move(frames)), py::cast(std::move(events)));
  }
  std::vector<audio::AudioEvent> finish() {
    py::gil_scoped_release release;
    audition_.finish();
    return audition_.takeEvents();
  }
  [[nodiscard]] const std::vector<audio::PitchTrack>& tracks() const { return audition_.tracks(); }
  [[nodiscard]] double cancellationDb() const { return audition_.cancellationDb(); }
  [[nodiscard]] std::int64_t samples() const { return next_sample_; }
  [[nodiscard]] std::int64_t invalidSamples() const { return audition_.invalidSamples(); }

 private:
  audio::Audition audition_;
  std::int64_t next_sample_ = 0;
};

}  // namespace

void defineAudition(py::module_& m) {
  // --- audition ---
  py::class_<audio::Peak>(m, "Peak")
      .def_readonly("f_hz", &audio::Peak::f_hz)
      .def_readonly("amplitude", &audio::Peak::amplitude)
      .def_readonly("phase_left", &audio::Peak::phase_left)
      .def_readonly("phase_right", &audio::Peak::phase_right)
      .def_readonly("level_left", &audio::Peak::level_left)
      .def_readonly("level_right", &audio::Peak::level_right);
  py::class_<audio::Direction>(m, "Direction")
      .def_readonly("h_alpha_deg", &audio::Direction::h_alpha_deg)
      .def_readonly("theta_deg", &audio::Direction::theta_deg)
      .def_readonly("confidence", &audio::Direction::confidence)
      .def_readonly("harmonics_used", &audio::Direction::harmonics_used);
  py::class_<audio::FramePitch>(m, "Pitch")
      .def_readonly("f0_hz", &audio::FramePitch::f0_hz)
      .def_readonly("harmonic_numbers", &audio::FramePitch::harmonic_numbers)
      .def_readonly("harmonics", &audio::FramePitch::harmonics)
      .def_readonly("fundamental_present", &audio::FramePitch::fundamental_present)
      .def_readonly("direction", &audio::FramePitch::direction);
  py::class_<audio::AnalysisFrame>(m, "AnalysisFrame")
      .def_readonly("t", &audio::AnalysisFrame::t)
      .def_readonly("peaks", &audio::AnalysisFrame::peaks)
      .def_readonly("pitches", &audio::AnalysisFrame::pitches)
      .def_readonly("burst_subbands", &audio::AnalysisFrame::burst_subbands)
      .def_readonly("motors_active", &audio::AnalysisFrame::motors_active)
      .def_property_readonly("power_db", [](const audio::AnalysisFrame& f) {
        return py::array_t<float>(static_cast<py::ssize_t>(f.power_db.size()), f.power_db.data());
      });
  py::class_<audio::AudioEvent>(m, "AudioEvent")
      .def_property_readonly("type",
                             [](const audio::AudioEvent& e) {
                               return e.type == audio::AudioEvent::Type::kOnset ? "onset"
                                                                                : "offset";
                             })
      .def_readonly("t", &audio::AudioEvent::t)
      .def_readonly("sound", &audio::AudioEvent::track)
      .def_readonly("f0_hz", &audio::AudioEvent::f0_hz)
      .def_readonly("broadband", &audio::AudioEvent::broadband)
      .def_readonly("h_alpha_deg", &audio::AudioEvent::h_alpha_deg)
      .def_readonly("azimuth_world_deg", &audio::AudioEvent::azimuth_world_deg)
      .def("__repr__", [](const audio::AudioEvent& e) {
        return std::string("AudioEvent(") +
               (e.type == audio::AudioEvent::Type::kOnset ? "onset" : "offset") +
               ", t=" + std::to_string(e.t) + ", f0_hz=" + std::to_string(e.f0_hz) +
               (e.broadband ? ", broadband" : "") +
               ", h_alpha_deg=" + std::to_string(e.h_alpha_deg) + ")";
      });
  py::class_<audio::PitchTrack>(m, "Sound")
      .def_readonly("id", &audio::PitchTrack::id)
      .def_readonly("f0_hz", &audio::PitchTrack::f0_hz)
      .def_readonly("broadband", &audio::PitchTrack::broadband)
      .def_readonly("harmonic_numbers", &audio::PitchTrack::harmonic_numbers)
      .def_readonly("onset_s", &audio::PitchTrack::onset_s)
      .def_readonly("offset_s", &audio::PitchTrack::offset_s)
      .def_readonly("h_alpha_deg", &audio::PitchTrack::h_alpha_deg)
      .def_readonly("confidence", &audio::PitchTrack::confidence)
      .def_readonly("ended", &audio::PitchTrack::ended)
      .def_readonly("direction_track", &audio::PitchTrack::direction_track)
      .def_readonly("world_direction_track", &audio::PitchTrack::world_direction_track)
      .def_readonly("azimuth_world_deg", &audio::PitchTrack::azimuth_world_deg);
  py::class_<PyAudition>(m, "Audition")
      .def(py::init<const py::kwargs&>())
      .def("feed", &PyAudition::feed, py::arg("block"), py::arg("motors_active") = false,
           py::arg("head_yaw_deg") = std::nullopt)
      .def("finish", &PyAudition::finish)
      .def_property_readonly("sounds", &PyAudition::tracks)
      .def_property_readonly("cancellation_db", &PyAudition::cancellationDb)
      .def_property_readonly("samples", &PyAudition::samples)
      .def_property_readonly("invalid_samples", &PyAudition::invalidSamples);
  m.def(
      "analyse_wav",
      [](const std::string& path, const std::string& motor_log, const std::string& head,
         double mic_spacing, bool cancellation) {
        experiment::WavAnalysisOptions o{path, motor_log, head, mic_spacing, !cancellation};
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = experiment::wavAnalysisJson(path, experiment::analyseWav(o));
        }
        return toPython(j);
      },
      py::arg("path"), py::arg("motor_log") = "", py::arg("head") = "sphere",
      py::arg("mic_spacing") = 0.18, py::arg("cancellation") = true);
}

}  // namespace avsa::python
