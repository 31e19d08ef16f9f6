// Real instruments and speech as source signals: General MIDI SoundFonts through FluidSynth and
// eSpeak NG's formant voices (docs/acoustics.md, "Sources").
#include <espeak-ng/espeak_ng.h>
#include <espeak-ng/speak_lib.h>
#include <fcntl.h>
#include <fluidsynth.h>
#include <glib.h>
#include <samplerate.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avsa/common/error.hpp"
#include "avsa/common/interrupt.hpp"
#include "avsa/robot/types.hpp"
#include "avsa/sim/acoustics.hpp"

namespace avsa::sim {
namespace {

constexpr int kFs = robot::AudioBlock::kSampleRate;
constexpr int kChunk = 48;  // 1 ms: the resolution of note times and of the vibrato's bend

RenderedSound finish(std::vector<float> x, const std::string& where) {
  // Trim the silent head and tail (a SoundFont's release dies away into denormals).
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::abs(v));
  if (!(peak > 0.0f) || !std::isfinite(peak))
    throw Error(where + ": the synthesised sound is silent");
  const float floor = peak * 1e-4f;  // -80 dB
  const auto last =
      std::find_if(x.rbegin(), x.rend(), [&](float v) { return std::abs(v) > floor; });
  x.resize(static_cast<std::size_t>(x.rend() - last));
  RenderedSound out;
  // Active level: 10 ms frames within 40 dB of the loudest frame.
  constexpr std::size_t kFrame = 480;
  std::vector<double> energy;
  for (std::size_t i = 0; i < x.size(); i += kFrame) {
    double e = 0.0;
    const std::size_t end = std::min(x.size(), i + kFrame);
    for (std::size_t k = i; k < end; ++k) e += static_cast<double>(x[k]) * x[k];
    energy.push_back(e / static_cast<double>(end - i));
  }
  const double loudest = *std::max_element(energy.begin(), energy.end());
  double sum = 0.0;
  std::size_t frames = 0;
  for (double e : energy) {
    if (e >= loudest * 1e-4) {
      sum += e;
      ++frames;
    }
  }
  out.active_rms = std::sqrt(sum / static_cast<double>(frames));
  out.samples = std::move(x);
  return out;
}

void requireFile(const std::filesystem::path& p, const std::string& field,
                 const std::string& hint) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw Error(field + " '" + p.string() + "': no such file" + hint);
}

template <class T, auto Delete>
struct Deleter {
  void operator()(T* p) const {
    if (p != nullptr) Delete(p);
  }
};
using FluidSettings =
    std::unique_ptr<fluid_settings_t, Deleter<fluid_settings_t, delete_fluid_settings>>;
using FluidSynth = std::unique_ptr<fluid_synth_t, Deleter<fluid_synth_t, delete_fluid_synth>>;
using FluidPlayer = std::unique_ptr<fluid_player_t, Deleter<fluid_player_t, delete_fluid_player>>;

/// While it lives, what FluidSynth and GLib (libinstpatch, which FluidSynth reads SoundFonts
/// with) would print is collected instead: errors and warnings are folded into avsa's own error
/// line (or logged as a warning when the sound renders), the rest goes to the debug log. Both
/// libraries keep one handler per process; the default ones are put back at scope exit.
class LibraryMessages {
 public:
  LibraryMessages() {
    for (const int level : {FLUID_PANIC, FLUID_ERR, FLUID_WARN, FLUID_INFO, FLUID_DBG})
      fluid_set_log_function(level, onFluid, this);
    previous_glib_ = g_log_set_default_handler(onGlib, this);
  }
  ~LibraryMessages() {
    for (const int level : {FLUID_PANIC, FLUID_ERR, FLUID_WARN, FLUID_INFO, FLUID_DBG})
      fluid_set_log_function(level, fluid_default_log_function, nullptr);
    g_log_set_default_handler(previous_glib_, nullptr);
  }
  LibraryMessages(const LibraryMessages&) = delete;
  LibraryMessages& operator=(const LibraryMessages&) = delete;

  /// " (FluidSynth: ...; GLib: ...)" for an error line, or "" when nothing was said.
  [[nodiscard]] std::string said() const {
    std::string out;
    for (const auto& m : messages_) out += (out.empty() ? " (" : "; ") + m;
    return out.empty() ? out : out + ")";
  }
  /// Logs what was said as one warning naming the source.
  void warnIfAny(const std::string& where) const {
    if (!messages_.empty()) spdlog::warn("{}: {}", where, said().substr(2, said().size() - 3));
  }

 private:
  static void onFluid(int level, const char* message, void* data) {
    auto* self = static_cast<LibraryMessages*>(data);
    const std::string text = message != nullptr ? message : "";
    if (level <= FLUID_WARN) {
      self->keep("FluidSynth: " + text);
    } else {
      spdlog::debug("FluidSynth: {}", text);
    }
  }
  static void onGlib(const gchar* domain, GLogLevelFlags level, const gchar* message,
                     gpointer data) {
    auto* self = static_cast<LibraryMessages*>(data);
    const std::string text = std::string(domain != nullptr ? domain : "GLib") + ": " +
                             (message != nullptr ? message : "");
    if ((level & (G_LOG_LEVEL_ERROR | G_LOG_LEVEL_CRITICAL | G_LOG_LEVEL_WARNING)) != 0) {
      self->keep(text);
    } else {
      spdlog::debug("{}", text);
    }
  }
  void keep(std::string m) {
    if (messages_.size() < 4) messages_.push_back(std::move(m));  // the first say enough
  }
  std::vector<std::string> messages_;
  GLogFunc previous_glib_ = nullptr;
};

/// finish() with what the libraries said: in its error, or logged as a warning.
RenderedSound finished(std::vector<float> x, const std::string& where,
                       const LibraryMessages& messages) {
  try {
    auto r = finish(std::move(x), where);
    messages.warnIfAny(where);
    return r;
  } catch (const Error& e) {
    throw Error(e.what() + messages.said());
  }
}

/// Renders kChunk frames (mono: the mean of FluidSynth's stereo pair) onto out.
void writeChunk(fluid_synth_t* synth, std::vector<float>& out) {
  float left[kChunk];
  float right[kChunk];
  fluid_synth_write_float(synth, kChunk, left, 0, 1, right, 0, 1);
  for (int i = 0; i < kChunk; ++i) out.push_back(0.5f * (left[i] + right[i]));
}

/// Renders until every voice has died away (at most 5 s more).
void drain(fluid_synth_t* synth, std::vector<float>& out) {
  for (int i = 0; i < 5 * kFs / kChunk && fluid_synth_get_active_voice_count(synth) > 0; ++i)
    writeChunk(synth, out);
}

}  // namespace

RenderedSound renderInstrument(const InstrumentSignal& sig, const std::string& where) {
  const std::string w = where + ": instrument";
  const LibraryMessages messages;
  requireFile(sig.soundfont, w + ".soundfont",
              sig.soundfont == kDefaultSoundfont
                  ? " (install Debian's timgm6mb-soundfont: bash tools/setup.sh)"
                  : "");
  if (sig.program < 0 || sig.program > 127)
    throw Error(w + ".program: " + std::to_string(sig.program) + "; expected 0..127 (GM, 0-based)");
  if (sig.midi.empty() == sig.notes.empty())
    throw Error(w + ": expected exactly one of notes (a list) and midi (a file)");
  if (!sig.midi.empty()) {
    requireFile(sig.midi, w + ".midi", "");
    if (fluid_is_midifile(sig.midi.c_str()) == 0)
      throw Error(w + ".midi '" + sig.midi.string() +
                  "': not a standard MIDI file (expected one starting with an MThd header)");
  }
  if (fluid_is_soundfont(sig.soundfont.c_str()) == 0)
    throw Error(w + ".soundfont '" + sig.soundfont.string() +
                "': not a SoundFont (expected a RIFF sfbk file, .sf2)");
  if (!(sig.vibrato_cents >= 0.0 && sig.vibrato_cents <= 200.0))
    throw Error(w + ".vibrato_cents: expected 0..200 cents");
  if (!(sig.vibrato_rate_hz > 0.0 && sig.vibrato_rate_hz <= 20.0))
    throw Error(w + ".vibrato_rate_hz: expected 0 < rate <= 20 Hz");
  for (std::size_t i = 0; i < sig.notes.size(); ++i) {
    const InstrumentNote& n = sig.notes[i];
    const std::string f = w + ".notes[" + std::to_string(i) + "]";
    if (n.key < 0 || n.key > 127) throw Error(f + ".key: expected a MIDI key 0..127");
    if (n.velocity < 1 || n.velocity > 127) throw Error(f + ".velocity: expected 1..127");
    if (!(n.start_s >= 0.0 && n.start_s < kMaxRenderedSoundS))
      throw Error(f + ".start_s: expected 0 to 600 s");
    if (!(n.duration_s > 0.0 && n.start_s + n.duration_s <= kMaxRenderedSoundS))
      throw Error(f +
                  ".duration_s: expected more than 0, the note ending by 600 s (a rendered "
                  "sound is held whole: docs/acoustics.md)");
  }

  FluidSettings settings(new_fluid_settings());
  if (!settings) throw Error(w + ": FluidSynth could not allocate its settings");
  fluid_settings_setnum(settings.get(), "synth.sample-rate", kFs);
  fluid_settings_setint(settings.get(), "synth.reverb.active", 0);
  fluid_settings_setint(settings.get(), "synth.chorus.active", 0);
  fluid_settings_setint(settings.get(), "synth.cpu-cores", 1);
  // The MIDI player advances with the rendered samples, not a wall clock: deterministic.
  fluid_settings_setstr(settings.get(), "player.timing-source", "sample");
  fluid_settings_setint(settings.get(), "synth.lock-memory", 0);
  FluidSynth synth(new_fluid_synth(settings.get()));
  if (!synth) throw Error(w + ": FluidSynth could not start a synthesiser");
  const int sfont = fluid_synth_sfload(synth.get(), sig.soundfont.c_str(), 1);
  if (sfont == FLUID_FAILED)
    throw Error(w + ".soundfont '" + sig.soundfont.string() +
                "': not a SoundFont FluidSynth reads" + messages.said());

  std::vector<float> out;
  if (!sig.midi.empty()) {
    FluidPlayer player(new_fluid_player(synth.get()));
    if (!player || fluid_player_add(player.get(), sig.midi.c_str()) != FLUID_OK)
      throw Error(w + ".midi '" + sig.midi.string() + "': not a MIDI file FluidSynth reads" +
                  messages.said());
    fluid_player_play(player.get());
    const auto cap = static_cast<std::size_t>(kMaxRenderedSoundS * kFs);
    for (std::size_t n = 0;
         fluid_player_get_status(player.get()) == FLUID_PLAYER_PLAYING && out.size() < cap; ++n) {
      if (n % 100 == 0) checkInterrupt("instrument synthesis (" + where + ")");  // every 0.1 s
      writeChunk(synth.get(), out);
    }
    if (out.size() >= cap)
      throw Error(w + ".midi '" + sig.midi.string() +
                  "': plays longer than 600 s (a rendered sound is held whole: "
                  "docs/acoustics.md)");
    player.reset();
    drain(synth.get(), out);
    return finished(std::move(out), w + ".midi '" + sig.midi.string() + "'", messages);
  }

  if (fluid_synth_program_select(synth.get(), 0, sfont, 0, sig.program) != FLUID_OK)
    throw Error(w + ".program: " + std::to_string(sig.program) + ": not in the SoundFont '" +
                sig.soundfont.string() + "'");
  struct Event {
    std::int64_t chunk;
    bool on;
    int key, velocity;
  };
  std::vector<Event> events;
  for (const InstrumentNote& n : sig.notes) {
    const auto on = std::llround(n.start_s * kFs / kChunk);
    const auto off = std::max(on + 1, std::llround((n.start_s + n.duration_s) * kFs / kChunk));
    events.push_back({on, true, n.key, n.velocity});
    events.push_back({off, false, n.key, 0});
  }
  // Offs before ons at the same time: a repeated key restarts.
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return a.chunk != b.chunk ? a.chunk < b.chunk : (!a.on && b.on);
  });
  const double depth = sig.vibrato_cents / 200.0 * 8192.0;  // bend units at +-2 semitones
  std::size_t next = 0;
  for (std::int64_t chunk = 0; next < events.size(); ++chunk) {
    if (chunk % 100 == 0) checkInterrupt("instrument synthesis (" + where + ")");  // every 0.1 s
    for (; next < events.size() && events[next].chunk == chunk; ++next) {
      const Event& e = events[next];
      if (e.on) {
        fluid_synth_noteon(synth.get(), 0, e.key, e.velocity);
      } else {
        fluid_synth_noteoff(synth.get(), 0, e.key);
      }
    }
    if (depth > 0.0) {
      const double t = static_cast<double>(chunk * kChunk) / kFs;
      const auto bend = static_cast<int>(
          std::lround(8192.0 + depth * std::sin(2.0 * M_PI * sig.vibrato_rate_hz * t)));
      fluid_synth_pitch_bend(synth.get(), 0, std::clamp(bend, 0, 16383));
    }
    writeChunk(synth.get(), out);
  }
  drain(synth.get(), out);
  return finished(std::move(out), w, messages);
}

namespace {

/// Writes all of [p, p + n) to fd (a pipe), through EINTR; false when the reader is gone.
bool writeAll(int fd, const void* p, std::size_t n) {
  const auto* c = static_cast<const char*>(p);
  while (n > 0) {
    const ssize_t k = ::write(fd, c, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    c += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

int onSpeech(short* wav, int count, espeak_EVENT* events) {
  if (wav == nullptr || count <= 0 || events == nullptr || events->user_data == nullptr) return 0;
  const int fd = *static_cast<int*>(events->user_data);
  return writeAll(fd, wav, sizeof(short) * static_cast<std::size_t>(count)) ? 0 : 1;
}

enum SpeechChild : int { kSpoken = 0, kNoStart = 10, kNoVoice = 11, kNoSynthesis = 12 };

/// The child's side: eSpeak NG from a fresh state (it carries pitch-flutter and noise state
/// from one utterance to the next, so that the same text spoken twice in one process differs),
/// the sample rate then the samples down the pipe, and an exit status.
[[noreturn]] void speakInChild(const SpeechSignal& sig, int fd) {
  espeak_ng_InitializePath(nullptr);
  // espeak_ng_* directly: espeak_Initialize would start a playback thread.
  if (espeak_ng_Initialize(nullptr) != ENS_OK ||
      espeak_ng_InitializeOutput(ENOUTPUT_MODE_SYNCHRONOUS, 0, nullptr) != ENS_OK)
    ::_exit(kNoStart);
  const std::int32_t rate = espeak_ng_GetSampleRate();
  if (espeak_SetVoiceByName(sig.voice.c_str()) != EE_OK) ::_exit(kNoVoice);
  espeak_SetParameter(espeakRATE, sig.words_per_minute, 0);
  espeak_SetParameter(espeakPITCH, sig.pitch, 0);
  espeak_SetParameter(espeakRANGE, sig.range, 0);
  espeak_SetSynthCallback(onSpeech);
  if (!writeAll(fd, &rate, sizeof rate)) ::_exit(kNoSynthesis);
  // Synchronous output: espeak_Synth returns when the whole text is synthesised.
  int out = fd;
  if (espeak_Synth(sig.text.c_str(), sig.text.size() + 1, 0, POS_CHARACTER, 0, espeakCHARS_UTF8,
                   nullptr, &out) != EE_OK)
    ::_exit(kNoSynthesis);
  ::_exit(kSpoken);
}

/// Closes a descriptor at scope exit.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

/// The eSpeak NG child: reaped by wait(); killed and reaped at scope exit otherwise (an error or
/// an interrupt while it speaks).
class SpeechProcess {
 public:
  explicit SpeechProcess(pid_t pid) : pid_(pid) {}
  ~SpeechProcess() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  SpeechProcess(const SpeechProcess&) = delete;
  SpeechProcess& operator=(const SpeechProcess&) = delete;
  /// Its exit status (-1 when a signal ended it).
  int wait() {
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_;
};

using Resampler = std::unique_ptr<SRC_STATE, Deleter<SRC_STATE, src_delete>>;

}  // namespace

RenderedSound renderSpeech(const SpeechSignal& sig, const std::string& where) {
  const std::string w = where + ": speech";
  if (sig.text.empty() || sig.text.size() > kMaxSpeechCharacters)
    throw Error(w + ".text: expected 1 to " + std::to_string(kMaxSpeechCharacters) +
                " characters (about 11 minutes of speech)");
  if (sig.pitch < 0 || sig.pitch > 100) throw Error(w + ".pitch: expected 0..100");
  if (sig.range < 0 || sig.range > 100) throw Error(w + ".range: expected 0..100");
  if (sig.words_per_minute < espeakRATE_MINIMUM || sig.words_per_minute > espeakRATE_MAXIMUM)
    throw Error(w + ".words_per_minute: expected " + std::to_string(espeakRATE_MINIMUM) + ".." +
                std::to_string(espeakRATE_MAXIMUM));
  if (!(sig.pause_s >= 0.0 && sig.pause_s <= 60.0)) throw Error(w + ".pause_s: expected 0..60 s");

  // Synthesised in a child process: the same text gives the same samples however many
  // utterances this process has spoken before.
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Error(w + ": no pipe for eSpeak NG");
  Fd read_end{fds[0]};
  Fd write_end{fds[1]};
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(w + ": could not start eSpeak NG's process");
  if (pid == 0) {
    // The parent's handlers clean up its staged outputs: not the child's business.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    ::close(fds[0]);
    // eSpeak NG's own messages would interleave with avsa's: its exit status says what failed.
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
    }
    speakInChild(sig, fds[1]);
  }
  SpeechProcess child(pid);
  ::close(write_end.fd);
  write_end.fd = -1;
  // The samples are resampled as they arrive (eSpeak's voices are 22.05 kHz; libsamplerate's
  // best sinc to 48 kHz), so that only the 48 kHz result is held, and an interrupt is seen
  // between two pieces (about 0.1 s of speech each).
  std::int32_t rate = 0;
  std::size_t rate_bytes = 0;
  Resampler resampler;
  std::vector<float> out;
  std::vector<float> in;
  std::vector<float> piece;
  std::size_t spoken = 0;
  char carry = 0;  // an odd byte: the first half of a sample split between two reads
  bool has_carry = false;
  char chunk[8192];
  const auto resample = [&](bool last) {
    SRC_DATA d{};
    d.data_in = in.data();
    d.input_frames = static_cast<long>(in.size());
    d.src_ratio = static_cast<double>(kFs) / rate;
    d.end_of_input = last ? 1 : 0;
    piece.resize(static_cast<std::size_t>(std::ceil(static_cast<double>(in.size()) * d.src_ratio)) +
                 256);
    for (;;) {
      d.data_out = piece.data();
      d.output_frames = static_cast<long>(piece.size());
      if (const int err = src_process(resampler.get(), &d); err != 0)
        throw Error(w + ": resampling to 48 kHz failed: " + src_strerror(err));
      out.insert(out.end(), piece.begin(), piece.begin() + d.output_frames_gen);
      d.data_in += d.input_frames_used;
      d.input_frames -= d.input_frames_used;
      if (d.input_frames == 0 && (!last || d.output_frames_gen == 0)) break;
    }
    in.clear();
  };
  for (;;) {
    checkInterrupt("speech synthesis (" + where + ")");  // `child` is killed as it goes
    const ssize_t k = ::read(read_end.fd, chunk, sizeof chunk);
    if (k < 0 && errno == EINTR) continue;  // a signal: checked above
    if (k <= 0) break;
    std::size_t at = 0;
    const auto n = static_cast<std::size_t>(k);
    while (rate_bytes < sizeof rate && at < n)
      reinterpret_cast<char*>(&rate)[rate_bytes++] = chunk[at++];
    if (rate_bytes < sizeof rate || at == n) continue;
    if (!resampler) {
      if (rate <= 0 || rate > 192000)
        throw Error(w + ": eSpeak NG gave a sample rate of " + std::to_string(rate) + " Hz");
      int err = 0;
      resampler.reset(src_new(SRC_SINC_BEST_QUALITY, 1, &err));
      if (!resampler) throw Error(w + ": resampling to 48 kHz failed: " + src_strerror(err));
    }
    for (; at < n; ++at) {
      if (!has_carry) {
        carry = chunk[at];
        has_carry = true;
        continue;
      }
      const char two[2] = {carry, chunk[at]};
      short sample = 0;
      std::memcpy(&sample, two, sizeof sample);
      in.push_back(static_cast<float>(sample) / 32768.0f);
      has_carry = false;
      ++spoken;
    }
    if (in.size() >= 2048) resample(false);
    if (out.size() > static_cast<std::size_t>(kMaxRenderedSoundS * kFs))
      throw Error(w +
                  ".text: its speech lasts longer than 600 s (a rendered sound is held "
                  "whole: docs/acoustics.md)");
  }
  const int code = child.wait();
  if (code == kNoStart)
    throw Error(w + ": eSpeak NG could not start (its data: Debian's espeak-ng-data)");
  if (code == kNoVoice)
    throw Error(w + ".voice '" + sig.voice + "': not an eSpeak NG voice (espeak-ng --voices)");
  if (code != kSpoken || rate_bytes < sizeof rate)
    throw Error(w + ": eSpeak NG failed to synthesise the text");
  if (spoken == 0 || !resampler) throw Error(w + ".text: eSpeak NG produced no sound for it");
  resample(true);
  RenderedSound s = finish(std::move(out), w);
  s.samples.resize(s.samples.size() + static_cast<std::size_t>(std::llround(sig.pause_s * kFs)),
                   0.0f);
  return s;
}

}  // namespace avsa::sim
