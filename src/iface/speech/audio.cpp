// Audio input and output through libsndfile (LGPL, linked dynamically) and libsamplerate (BSD).
#include <samplerate.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>

#include "iface/base/file_io.h"
#include "iface/speech/dynlib.h"
#include "iface/speech/speech.h"

namespace iface::speech {

namespace {

// libsndfile is loaded when audio is first read or written (dynlib.h says why). The functions:
#define IFACE_SNDFILE_FUNCTIONS(X)                                                                  \
  X(sf_open) X(sf_open_virtual) X(sf_close) X(sf_command) X(sf_strerror) X(sf_error) X(sf_readf_float) \
  X(sf_writef_float)

IFACE_DYNAMIC_API(SndfileApi, "libsndfile.so.1", "libsndfile1", IFACE_SNDFILE_FUNCTIONS);

// The functions; openAudio and writeWav check that they were all found before any other use.
const SndfileApi& sndfile() {
  static const SndfileApi api;
  return api;
}

struct SndCloser {
  void operator()(SNDFILE* f) const { sndfile().sf_close(f); }
};
using SndPtr = std::unique_ptr<SNDFILE, SndCloser>;

// Below this rate the recognizer's 130-6800 Hz filter bank (feat.params) sees no upper formants.
// Unit: hertz.
constexpr int kLowRateWarning = 11025;

int bitsOf(int format) {
  switch (format & SF_FORMAT_SUBMASK) {
    case SF_FORMAT_PCM_S8:
    case SF_FORMAT_PCM_U8:
    case SF_FORMAT_ULAW:
    case SF_FORMAT_ALAW:
      return 8;
    case SF_FORMAT_PCM_16:
      return 16;
    case SF_FORMAT_PCM_24:
      return 24;
    case SF_FORMAT_PCM_32:
    case SF_FORMAT_FLOAT:
      return 32;
    case SF_FORMAT_DOUBLE:
      return 64;
    default:
      return 0;
  }
}

std::string describeFormat(int format) {
  SF_FORMAT_INFO major{}, sub{};
  major.format = format & SF_FORMAT_TYPEMASK;
  sub.format = format & SF_FORMAT_SUBMASK;
  std::string out;
  if (sndfile().sf_command(nullptr, SFC_GET_FORMAT_INFO, &major, sizeof(major)) == 0 && major.name) out = major.name;
  if (sndfile().sf_command(nullptr, SFC_GET_FORMAT_INFO, &sub, sizeof(sub)) == 0 && sub.name) out += std::string(", ") + sub.name;
  return out;
}

// libsndfile reads from memory (sf_open_virtual), so that the bytes come through the project's
// file reading (iface/base/file_io) like every other input.
struct MemoryFile {
  const std::string* bytes = nullptr;
  sf_count_t pos = 0;
};
sf_count_t memLength(void* user) { return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes->size()); }
sf_count_t memSeek(sf_count_t offset, int whence, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  sf_count_t size = static_cast<sf_count_t>(m->bytes->size());
  sf_count_t p = whence == SEEK_SET ? offset : whence == SEEK_CUR ? m->pos + offset : size + offset;
  m->pos = std::clamp<sf_count_t>(p, 0, size);
  return m->pos;
}
sf_count_t memRead(void* ptr, sf_count_t count, void* user) {
  auto* m = static_cast<MemoryFile*>(user);
  sf_count_t size = static_cast<sf_count_t>(m->bytes->size());
  sf_count_t n = std::max<sf_count_t>(0, std::min(count, size - m->pos));
  if (n > 0) std::memcpy(ptr, m->bytes->data() + m->pos, static_cast<std::size_t>(n));
  m->pos += n;
  return n;
}
sf_count_t memWrite(const void*, sf_count_t, void*) { return 0; }
sf_count_t memTell(void* user) { return static_cast<MemoryFile*>(user)->pos; }

// Unit: bytes (an hour of 48 kHz stereo 32-bit float is about 1.4 GB; WAV files larger than this
// are refused before they are read).
constexpr std::size_t kMaxAudioBytes = std::size_t{1536} << 20;

// The one place audio bytes are read from the file system.
Result<std::string> readAudioBytes(const std::string& path) {
  Result<std::string> bytes = readFile(path, kMaxAudioBytes);
  if (!bytes) return Result<std::string>::failure(path + ": error: cannot read the audio file: " + bytes.error());
  if (bytes->empty()) return Result<std::string>::failure(path + ": error: the audio file is empty");
  return bytes;
}

struct OpenAudio {
  std::string bytes;
  MemoryFile mem;
  SF_VIRTUAL_IO io{memLength, memSeek, memRead, memWrite, memTell};
  SndPtr file;
};

// Opens a file for reading, or a message naming it and what is wrong.
Result<std::unique_ptr<OpenAudio>> openAudio(const std::string& path, SF_INFO& info) {
  using R = Result<std::unique_ptr<OpenAudio>>;
  Result<std::string> bytes = readAudioBytes(path);
  if (!bytes) return R::failure(bytes.error());
  if (!sndfile().lib.error().empty()) return R::failure(path + ": error: " + sndfile().lib.error());
  auto a = std::make_unique<OpenAudio>();
  a->bytes = std::move(*bytes);
  a->mem.bytes = &a->bytes;
  info = SF_INFO{};
  SNDFILE* f = sndfile().sf_open_virtual(&a->io, SFM_READ, &info, &a->mem);
  if (!f)
    return R::failure(path + ": error: not a readable audio file (" + sndfile().sf_strerror(nullptr) +
                      "); WAV, AIFF, FLAC and Ogg Vorbis are read");
  a->file.reset(f);
  if (info.channels < 1 || info.samplerate < 1000 || info.samplerate > 768000 || info.frames < 0)
    return R::failure(path + ": error: the audio header is corrupt (" + std::to_string(info.channels) +
                      " channels at " + std::to_string(info.samplerate) + " Hz)");
  return R(std::move(a));
}

// Reads every frame as mono floats (channels averaged).
Result<std::vector<float>> readMono(SNDFILE* f, const SF_INFO& info, const std::string& path) {
  double seconds = static_cast<double>(info.frames) / info.samplerate;
  if (seconds > kMaxAudioSeconds)
    return Result<std::vector<float>>::failure(path + ": error: the recording is " + std::to_string(int(seconds)) +
                                               " s long; at most " + std::to_string(int(kMaxAudioSeconds)) + " s are read");
  std::vector<float> mono;
  mono.reserve(static_cast<std::size_t>(info.frames));
  // Unit: frames per read (a second at 48 kHz).
  constexpr sf_count_t kBlock = 48000;
  std::vector<float> buf(static_cast<std::size_t>(kBlock) * static_cast<std::size_t>(info.channels));
  for (;;) {
    sf_count_t n = sndfile().sf_readf_float(f, buf.data(), kBlock);
    if (n <= 0) break;
    for (sf_count_t i = 0; i < n; ++i) {
      float s = 0;
      for (int c = 0; c < info.channels; ++c) s += buf[static_cast<std::size_t>(i * info.channels + c)];
      mono.push_back(s / static_cast<float>(info.channels));
    }
  }
  if (sndfile().sf_error(f) != SF_ERR_NO_ERROR)
    return Result<std::vector<float>>::failure(path + ": error: the audio data is corrupt (" + sndfile().sf_strerror(f) + ")");
  if (mono.empty()) return Result<std::vector<float>>::failure(path + ": error: the audio file holds no samples");
  return mono;
}

}  // namespace

std::vector<float> resample(const std::vector<float>& in, int from_rate, int to_rate) {
  if (from_rate == to_rate || in.empty()) return in;
  double ratio = static_cast<double>(to_rate) / from_rate;
  std::vector<float> out(static_cast<std::size_t>(std::ceil(in.size() * ratio)) + 16);
  SRC_DATA d{};
  d.data_in = in.data();
  d.input_frames = static_cast<long>(in.size());
  d.data_out = out.data();
  d.output_frames = static_cast<long>(out.size());
  d.src_ratio = ratio;
  // SRC_SINC_FASTEST: a band-limited sinc converter (about 97 dB SNR), ample for speech features.
  if (src_simple(&d, SRC_SINC_FASTEST, 1) != 0) {
    // Linear interpolation as a last resort (src_simple only fails on a bad ratio).
    out.assign(static_cast<std::size_t>(in.size() * ratio), 0.0f);
    for (std::size_t i = 0; i < out.size(); ++i) {
      double x = i / ratio;
      std::size_t j = std::min(in.size() - 1, static_cast<std::size_t>(x));
      std::size_t k = std::min(in.size() - 1, j + 1);
      double f = x - static_cast<double>(j);
      out[i] = static_cast<float>(in[j] * (1 - f) + in[k] * f);
    }
    return out;
  }
  out.resize(static_cast<std::size_t>(d.output_frames_gen));
  return out;
}

Result<Audio> loadAudio(const std::string& path, DiagnosticSink& sink) {
  SF_INFO info{};
  auto f = openAudio(path, info);
  if (!f) return Result<Audio>::failure(f.error());
  Result<std::vector<float>> mono = readMono((*f)->file.get(), info, path);
  if (!mono) return Result<Audio>::failure(mono.error());
  Audio a;
  a.source_rate = info.samplerate;
  a.source_channels = info.channels;
  a.source_bits = bitsOf(info.format);
  a.format = describeFormat(info.format);
  SourceLoc file_loc{internFileName(path), 0, 0};
  if (a.source_bits == 8)
    sink.warning(file_loc, path + ": 8-bit audio (" + a.format + "): its noise floor (about -48 dB) lowers recognition accuracy");
  if (info.samplerate < kLowRateWarning)
    sink.warning(file_loc, path + ": sampled at " + std::to_string(info.samplerate) +
                               " Hz; the recognizer expects 16000 Hz speech and misses the upper formants");
  std::size_t clipped = 0;
  float peak = 0;
  for (float s : *mono) {
    float m = std::fabs(s);
    peak = std::max(peak, m);
    if (m >= 0.999f) ++clipped;
  }
  if (clipped > mono->size() / 1000 + 10)
    sink.warning(file_loc, path + ": " + std::to_string(clipped) + " samples are clipped");
  std::vector<float> r = resample(*mono, info.samplerate, kRecognizerRate);
  a.samples.resize(r.size());
  for (std::size_t i = 0; i < r.size(); ++i)
    a.samples[i] = static_cast<std::int16_t>(std::lround(std::clamp(r[i], -1.0f, 1.0f) * 32767.0f));
  a.seconds = static_cast<double>(mono->size()) / info.samplerate;
  return a;
}

Result<RawAudio> loadAudioRaw(const std::string& path) {
  SF_INFO info{};
  auto f = openAudio(path, info);
  if (!f) return Result<RawAudio>::failure(f.error());
  Result<std::vector<float>> mono = readMono((*f)->file.get(), info, path);
  if (!mono) return Result<RawAudio>::failure(mono.error());
  RawAudio r;
  r.samples = std::move(*mono);
  r.rate = info.samplerate;
  return r;
}

Result<RawAudio> mixSoundtrack(const std::vector<SoundPlacement>& sounds, double duration, DiagnosticSink& sink) {
  std::vector<RawAudio> inputs;
  int rate = 0;
  for (const SoundPlacement& s : sounds) {
    Result<RawAudio> a = loadAudioRaw(s.path);
    if (!a) return Result<RawAudio>::failure(a.error());
    rate = std::max(rate, a->rate);
    inputs.push_back(std::move(*a));
  }
  // Unit: hertz (48 kHz is what web audio runs at; higher rates carry nothing for speech).
  rate = std::min(std::max(rate, 8000), 48000);
  RawAudio mix;
  mix.rate = rate;
  mix.samples.assign(static_cast<std::size_t>(std::llround(duration * rate)), 0.0f);
  for (std::size_t i = 0; i < sounds.size(); ++i) {
    std::vector<float> x = resample(inputs[i].samples, inputs[i].rate, rate);
    std::size_t at = static_cast<std::size_t>(std::llround(sounds[i].time * rate));
    std::size_t fits = at < mix.samples.size() ? mix.samples.size() - at : 0;
    if (x.size() > fits)
      sink.warning(sounds[i].loc, "the sound '" + sounds[i].path + "' runs " +
                                      std::to_string(double(x.size() - fits) / rate) +
                                      " s past the end of the scene and is cut there");
    for (std::size_t k = 0; k < std::min(fits, x.size()); ++k) mix.samples[at + k] += x[k];
  }
  return mix;
}

Result<void> writeWav(const std::string& path, const std::vector<float>& samples, int rate) {
  auto failed = [&](const std::string& why) { return Result<void>::failure(ErrorCode::kIoError, path + ": error: " + why); };
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  if (!sndfile().lib.error().empty()) return failed(sndfile().lib.error());
  std::string tmp = path + ".tmp";
  SNDFILE* f = sndfile().sf_open(tmp.c_str(), SFM_WRITE, &info);
  if (!f) return failed(std::string("cannot write the audio file (") + sndfile().sf_strerror(nullptr) + ")");
  // Clip instead of wrapping around when the mix exceeds full scale.
  sndfile().sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  sf_count_t n = sndfile().sf_writef_float(f, samples.data(), static_cast<sf_count_t>(samples.size()));
  sndfile().sf_close(f);
  if (n != static_cast<sf_count_t>(samples.size()) || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return failed("cannot write the audio file");
  }
  return Result<void>::success();
}

}  // namespace iface::speech
