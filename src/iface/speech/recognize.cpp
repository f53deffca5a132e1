// Phoneme recognition and forced alignment with PocketSphinx 5prealpha (BSD) and its US English
// acoustic model (Debian pocketsphinx-en-us): a semi-continuous ("ptm") HMM set of 39 phonemes.
//
// Free recognition uses PocketSphinx's allphone search (a phone loop weighted by the model's
// phonetic trigram, en-us-phone.lm.bin) with context-independent phones, which is about ten times
// faster than the triphone loop at a similar phone accuracy. Alignment turns the transcript into a
// finite-state grammar whose "words" are single phonemes: the phonemes of every word in order,
// with optional silence only between words. The FSG search then gives each phoneme's frames.
#include <pocketsphinx.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cmath>
#include <condition_variable>
#include <memory>
#include <string>
#include <mutex>
#include <thread>

#include "iface/base/text.h"
#include "iface/speech/dynlib.h"
#include "iface/speech/speech.h"

// sphinxbase's fsg_model.h, included after pocketsphinx.h (which brings the sphinxbase types).
#include <fsg_model.h>

namespace iface::speech {

namespace {

// PocketSphinx is loaded when speech is first recognized (dynlib.h says why). The functions used:
#define IFACE_SPHINX_FUNCTIONS(X)                                                                   \
  X(cmd_ln_init) X(cmd_ln_free_r) X(ps_args) X(ps_init) X(ps_free) X(ps_add_word) X(ps_start_utt)  \
  X(ps_process_raw) X(ps_end_utt) X(ps_get_hyp) X(ps_seg_iter) X(ps_seg_next) X(ps_seg_frames)     \
  X(ps_seg_word) X(ps_set_allphone_file) X(ps_set_search) X(ps_get_logmath) X(ps_set_fsg)          \
  X(fsg_model_init) X(fsg_model_add_silence) X(fsg_model_word_add) X(fsg_model_trans_add)         \
  X(fsg_model_free)

// The soname; sphinxbase, which holds the fsg_model functions, comes with it.
IFACE_DYNAMIC_API(SphinxApi, "libpocketsphinx.so.3", "libpocketsphinx3", IFACE_SPHINX_FUNCTIONS);

// The functions; makeDecoder checks that they were all found before any other use.
const SphinxApi& sphinx() {
  static const SphinxApi api;
  return api;
}

}  // namespace

namespace {

// PocketSphinx frames: 100 per second (-frate default). Unit: frames/s.
constexpr double kFrameRate = 100.0;

// Free recognition works on blocks of about this length, cut at the quietest frame near the mark,
// so that long recordings show progress and keep memory bounded. Unit: seconds.
constexpr double kBlockSeconds = 20.0;
// How far from the mark the cut may move to find a quiet frame. Unit: seconds.
constexpr double kCutSearch = 2.0;

// Language weight of the phonetic model. PocketSphinx's default (6.5) is tuned for words; with a
// phone loop it drops most phonemes of synthetic and clear speech. 3 keeps them (measured on
// espeak-ng sentences and the pocketsphinx-testdata "go forward" clip; docs/lipsync.md).
constexpr const char* kPhoneLanguageWeight = "3.0";

// Silence penalty: probability of an optional silence between two words of the grammar.
constexpr float kSilenceProb = 0.1f;

struct DecoderFree {
  void operator()(ps_decoder_t* d) const { sphinx().ps_free(d); }
};
using Decoder = std::unique_ptr<ps_decoder_t, DecoderFree>;

const char* const kPhoneWords[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH", "EH", "ER", "EY",
                                   "F",  "G",  "HH", "IH", "IY", "JH", "K",  "L",  "M",  "N",  "NG", "OW", "OY",
                                   "P",  "R",  "S",  "SH", "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};

Result<Decoder> makeDecoder(const RecognizerOptions& o) {
  if (!sphinx().lib.error().empty()) return Result<Decoder>::failure(sphinx().lib.error());
  std::string hmm = o.model_dir + "/en-us";
  // -dither: the synthetic and digitally silent stretches of a recording give log(0) filter-bank
  // energies without it; a fixed seed keeps the results reproducible. -logfn: PocketSphinx logs
  // to stderr otherwise.
  cmd_ln_t* config = sphinx().cmd_ln_init(nullptr, sphinx().ps_args(), TRUE, "-hmm", hmm.c_str(), "-logfn", "/dev/null", "-dither",
                                 "yes", "-seed", "1", "-allphone_ci", "yes", "-lw", kPhoneLanguageWeight, "-bestpath",
                                 "no", nullptr);
  if (!config) return Result<Decoder>::failure("cannot configure the recognizer");
  ps_decoder_t* ps = sphinx().ps_init(config);
  sphinx().cmd_ln_free_r(config);
  if (!ps) return Result<Decoder>::failure(hmm + ": error: the recognizer cannot load its acoustic model");
  // The phonemes as one-phone words (the decoder starts with only the filler dictionary).
  // update = TRUE only for the last: the search structures are rebuilt once.
  const std::size_t n = std::size(kPhoneWords);
  for (std::size_t i = 0; i < n; ++i) sphinx().ps_add_word(ps, kPhoneWords[i], kPhoneWords[i], i + 1 == n ? TRUE : FALSE);
  return Decoder(ps);
}

// Shows progress on a terminal while one long call runs (the FSG search processes the whole
// utterance at once; the callback gets the elapsed time).
class Ticker {
 public:
  Ticker(const RecognizerOptions& o, double total) : o_(o), total_(total) {
    if (!o_.progress) return;
    thread_ = std::thread([this] {
      auto t0 = std::chrono::steady_clock::now();
      std::unique_lock<std::mutex> lock(m_);
      while (!cv_.wait_for(lock, std::chrono::milliseconds(250), [this] { return done_; })) {
        double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        // An estimate: alignment runs at about 0.05 s per second of audio on one core.
        o_.progress(std::min(total_ * 0.99, elapsed / 0.05), total_);
      }
    });
  }
  ~Ticker() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(m_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  const RecognizerOptions& o_;
  double total_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  bool done_ = false;
};

// Decodes samples[begin, end) as one utterance with the current search; appends the segments
// (times offset by begin). False when the search found no path.
bool decode(ps_decoder_t* ps, const std::vector<std::int16_t>& samples, std::size_t begin, std::size_t end,
            std::vector<Phone>& out) {
  if (end <= begin) return true;
  if (sphinx().ps_start_utt(ps) < 0) return false;
  sphinx().ps_process_raw(ps, samples.data() + begin, end - begin, FALSE, TRUE);
  sphinx().ps_end_utt(ps);
  std::int32_t score = 0;
  const char* hyp = sphinx().ps_get_hyp(ps, &score);
  if (!hyp) return false;
  double offset = static_cast<double>(begin) / kRecognizerRate;
  for (ps_seg_t* seg = sphinx().ps_seg_iter(ps); seg; seg = sphinx().ps_seg_next(seg)) {
    int sf = 0, ef = 0;
    sphinx().ps_seg_frames(seg, &sf, &ef);
    std::string w = sphinx().ps_seg_word(seg);
    std::string p = isPhone(w) && w != "SIL" ? w : "SIL";  // <sil>, <s>, </s>, [NOISE], +SPN+ ... are rest
    Phone ph{p, offset + sf / kFrameRate, offset + (ef + 1) / kFrameRate, -1};
    if (!out.empty() && out.back().phone == "SIL" && p == "SIL") {
      out.back().end = ph.end;
    } else {
      out.push_back(ph);
    }
  }
  return true;
}

// Fills the gaps between segments with silence, clamps to the audio and orders them.
void tidy(Transcription& t) {
  std::vector<Phone> out;
  double time = 0;
  for (Phone p : t.phones) {
    p.start = std::max(p.start, time);
    p.end = std::min(p.end, t.duration);
    if (p.end <= p.start) continue;
    if (p.start > time + 1e-9) {
      if (!out.empty() && out.back().phone == "SIL") out.back().end = p.start;
      else out.push_back({"SIL", time, p.start, -1});
    }
    if (!out.empty() && out.back().phone == "SIL" && p.phone == "SIL") out.back().end = p.end;
    else out.push_back(p);
    time = p.end;
  }
  if (time < t.duration) {
    if (!out.empty() && out.back().phone == "SIL") out.back().end = t.duration;
    else out.push_back({"SIL", time, t.duration, -1});
  }
  t.phones = std::move(out);
}

// Speech energy check: the fraction of 10 ms frames above a fixed level. Unit: RMS in 16-bit
// sample units (about -50 dBFS).
constexpr double kSpeechRms = 100.0;

double voicedFraction(const Audio& a, std::size_t begin = 0, std::size_t end = SIZE_MAX) {
  end = std::min(end, a.samples.size());
  std::size_t frame = kRecognizerRate / 100, loud = 0, frames = 0;
  for (std::size_t i = begin; i + frame <= end; i += frame, ++frames) {
    double e = 0;
    for (std::size_t j = i; j < i + frame; ++j) e += double(a.samples[j]) * a.samples[j];
    if (std::sqrt(e / frame) > kSpeechRms) ++loud;
  }
  return frames ? double(loud) / frames : 0.0;
}

}  // namespace

std::string checkModel(const RecognizerOptions& o) {
  for (const char* f : {"/en-us/mdef", "/en-us/means", "/en-us-phone.lm.bin", "/cmudict-en-us.dict"}) {
    std::string p = o.model_dir + f;
    if (std::FILE* fp = std::fopen(p.c_str(), "rb")) {
      std::fclose(fp);
    } else {
      return p + ": error: the speech model is missing (Debian package pocketsphinx-en-us)";
    }
  }
  return "";
}

Result<Transcription> recognizePhonemes(const Audio& audio, const RecognizerOptions& o, DiagnosticSink& sink) {
  Transcription t;
  t.method = "phoneme recognition";
  t.duration = audio.seconds;
  if (voicedFraction(audio) < 0.005) {
    sink.warning({}, "no speech found (the recording is silent): the mouth stays at rest");
    t.phones.push_back({"SIL", 0, t.duration, -1});
    return t;
  }
  Result<Decoder> ps = makeDecoder(o);
  if (!ps) return Result<Transcription>::failure(ps.error());
  std::string lm = o.model_dir + "/en-us-phone.lm.bin";
  if (sphinx().ps_set_allphone_file(ps->get(), "phones", lm.c_str()) < 0 || sphinx().ps_set_search(ps->get(), "phones") < 0)
    return Result<Transcription>::failure(lm + ": error: cannot load the phonetic language model");
  const std::size_t n = audio.samples.size();
  const std::size_t block = static_cast<std::size_t>(kBlockSeconds * kRecognizerRate);
  const std::size_t search = static_cast<std::size_t>(kCutSearch * kRecognizerRate);
  const std::size_t frame = kRecognizerRate / 100;
  std::size_t begin = 0;
  double unrecognized = 0;  // seconds of sound in blocks the search found no path through
  while (begin < n) {
    std::size_t end = n;
    if (n - begin > block + search) {
      // The quietest 10 ms frame within kCutSearch of the mark.
      std::size_t mark = begin + block, best = mark;
      double best_e = 1e300;
      for (std::size_t i = mark - search; i + frame < mark + search; i += frame) {
        double e = 0;
        for (std::size_t j = i; j < i + frame; ++j) e += double(audio.samples[j]) * audio.samples[j];
        if (e < best_e) best_e = e, best = i + frame / 2;
      }
      end = best;
    }
    if (!decode(ps->get(), audio.samples, begin, end, t.phones)) {
      // A block without a path: silence (tidy() fills it) unless it holds sound.
      if (voicedFraction(audio, begin, end) >= 0.005) unrecognized += double(end - begin) / kRecognizerRate;
    }
    begin = end;
    if (o.progress) o.progress(begin / double(kRecognizerRate), audio.seconds);
  }
  if (unrecognized > 0)
    sink.warning({}, "no phonemes recognized in " + formatDouble(std::round(unrecognized * 10) / 10) +
                         " s of sound: the mouth stays at rest there");
  tidy(t);
  return t;
}

Result<Transcription> alignTranscript(const Audio& audio, const std::vector<Pronounced>& words,
                                      const RecognizerOptions& o, DiagnosticSink& sink) {
  if (words.empty()) {
    sink.warning({}, "the transcript has no words: free phoneme recognition instead");
    return recognizePhonemes(audio, o, sink);
  }
  if (voicedFraction(audio) < 0.005) {
    sink.warning({}, "no speech found (the recording is silent) although the transcript has " +
                         std::to_string(words.size()) + " words: the mouth stays at rest");
    Transcription t;
    t.method = "alignment";
    t.duration = audio.seconds;
    t.phones.push_back({"SIL", 0, t.duration, -1});
    return t;
  }
  Result<Decoder> ps = makeDecoder(o);
  if (!ps) return Result<Transcription>::failure(ps.error());
  // The grammar: state 0, then one transition per phoneme; the states between words (and at both
  // ends) get an optional silence self-loop.
  std::size_t n_phones = 0;
  for (const Pronounced& w : words) n_phones += w.phones.size();
  fsg_model_t* fsg = sphinx().fsg_model_init("align", sphinx().ps_get_logmath(ps->get()), 1.0f, static_cast<std::int32_t>(n_phones + 1));
  std::vector<int> phone_word;  // transcript word of each grammar phoneme
  std::int32_t state = 0;
  sphinx().fsg_model_add_silence(fsg, "<sil>", 0, kSilenceProb);
  for (std::size_t wi = 0; wi < words.size(); ++wi) {
    for (const std::string& p : words[wi].phones) {
      std::int32_t wid = sphinx().fsg_model_word_add(fsg, p.c_str());
      sphinx().fsg_model_trans_add(fsg, state, state + 1, 0, wid);
      phone_word.push_back(static_cast<int>(wi));
      ++state;
    }
    sphinx().fsg_model_add_silence(fsg, "<sil>", state, kSilenceProb);
  }
  fsg->start_state = 0;
  fsg->final_state = state;
  if (sphinx().ps_set_fsg(ps->get(), "align", fsg) < 0 || sphinx().ps_set_search(ps->get(), "align") < 0) {
    sphinx().fsg_model_free(fsg);
    return Result<Transcription>::failure("cannot build the alignment grammar");
  }
  sphinx().fsg_model_free(fsg);  // the search keeps its own reference
  Transcription t;
  t.method = "alignment";
  t.duration = audio.seconds;
  bool ok = false;
  {
    Ticker ticker(o, audio.seconds);
    ok = decode(ps->get(), audio.samples, 0, audio.samples.size(), t.phones);
  }
  if (!ok) {
    sink.warning({}, "the transcript does not match the recording (the alignment cannot reach its last word): "
                     "free phoneme recognition instead; the word times are lost");
    return recognizePhonemes(audio, o, sink);
  }
  // Number the phonemes in grammar order to recover their words.
  std::size_t k = 0;
  for (Phone& p : t.phones) {
    if (p.phone == "SIL") continue;
    if (k < phone_word.size()) p.word = phone_word[k];
    ++k;
  }
  tidy(t);
  for (std::size_t wi = 0; wi < words.size(); ++wi) {
    Word w{words[wi].word.text, -1, -1, words[wi].guessed, words[wi].word.loc};
    for (const Phone& p : t.phones) {
      if (p.word != static_cast<int>(wi)) continue;
      if (w.start < 0) w.start = p.start;
      w.end = p.end;
    }
    if (w.start < 0) w.start = w.end = t.words.empty() ? 0 : t.words.back().end;
    t.words.push_back(w);
  }
  // A plausibility check on the result: a transcript much longer than the speech squeezes its
  // phonemes into one frame each. Unit: seconds per phoneme (a tenth of normal speech's ~0.08).
  std::size_t squeezed = 0;
  for (const Word& w : t.words)
    if (w.end - w.start < 0.03 * 1.5) ++squeezed;
  if (squeezed * 4 > t.words.size())
    sink.warning({}, std::to_string(squeezed) + " of " + std::to_string(t.words.size()) +
                         " words got almost no time: the transcript may not match the recording");
  return t;
}

}  // namespace iface::speech
