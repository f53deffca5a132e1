// Speech as an input to the animator: audio in, timed phonemes, the paper's lip positions out.
//
// Wey & Zuffo 2000, section 3: the lips group plays "a set of eight mouth positions that mimics
// most of the phonemes of the English language" (Preston Blair's chart). This module turns a voice
// recording (phoneme recognition or alignment against a transcript), a line of text (a duration
// model) or another tool's cue file into timed phonemes, maps them onto the eight positions with
// coarticulation rules, and writes an action in the paper's language (docs/lipsync.md).
//
// Units: times in seconds; sample rates in hertz. No third-party type appears here (PocketSphinx,
// libsndfile and libsamplerate stay inside the .cpp files).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "iface/base/diagnostics.h"
#include "iface/base/result.h"

namespace iface::speech {

// ---- Audio -------------------------------------------------------------------------------------

// The recognizer's input rate (the US English acoustic model was trained on 16 kHz speech).
// Unit: hertz.
inline constexpr int kRecognizerRate = 16000;

// Audio longer than this is refused (the recognizer keeps the whole utterance in memory).
// Unit: seconds (one hour).
inline constexpr double kMaxAudioSeconds = 3600.0;

struct Audio {
  std::vector<std::int16_t> samples;  // mono, kRecognizerRate
  double seconds = 0.0;               // length. Unit: seconds.
  int source_rate = 0;                // the file's rate. Unit: hertz.
  int source_channels = 0;
  int source_bits = 0;                // bits per sample of the file's encoding (0 when not PCM)
  std::string format;                 // "WAV 16-bit PCM", ...
};

// Reads an audio file (whatever libsndfile reads: WAV, AIFF, FLAC, Ogg Vorbis, ...), mixes its
// channels down and resamples it to kRecognizerRate. Every read of audio goes through here (one
// place to switch to a resource resolver). Errors name the file; warnings (8-bit audio, a low
// sample rate, clipping) go to the sink.
Result<Audio> loadAudio(const std::string& path, DiagnosticSink& sink);

// Reads a file into float samples at its own rate, mixed down to mono (for the baker's soundtrack).
struct RawAudio {
  std::vector<float> samples;  // mono, in [-1, 1]
  int rate = 0;                // Unit: hertz.
};
Result<RawAudio> loadAudioRaw(const std::string& path);

// Resamples mono float samples from one rate to another (libsamplerate's best sinc converter).
std::vector<float> resample(const std::vector<float>& in, int from_rate, int to_rate);

// The sounds of a scene mixed into one soundtrack of exactly `duration` seconds (so that it loops
// with the animation): each file placed at its time, at the highest of the files' rates (others
// resampled). A sound running past the end is cut, with a warning at its place.
struct SoundPlacement {
  double time = 0.0;  // Unit: seconds.
  std::string path;
  SourceLoc loc;
};
Result<RawAudio> mixSoundtrack(const std::vector<SoundPlacement>& sounds, double duration, DiagnosticSink& sink);

// Writes mono float samples as 16-bit PCM WAV. A failure's message names the path.
Result<void> writeWav(const std::string& path, const std::vector<float>& samples, int rate);

// ---- Phonemes ----------------------------------------------------------------------------------

// A phoneme with its time. `phone` is an ARPAbet symbol without stress (the CMU dictionary's
// 39 phonemes, "AA" ... "ZH") or "SIL" for silence, breath and noise.
struct Phone {
  std::string phone;
  double start = 0.0;  // Unit: seconds.
  double end = 0.0;    // Unit: seconds.
  int word = -1;       // index in Transcription::words, -1 for silence or unknown
};

struct Word {
  std::string text;    // as written in the transcript (lower case)
  double start = 0.0;  // Unit: seconds.
  double end = 0.0;    // Unit: seconds.
  bool guessed = false;  // pronunciation from letter-to-sound rules (not in the dictionary)
  SourceLoc loc;       // where it is in the transcript
};

struct Transcription {
  std::vector<Phone> phones;  // in time order, not overlapping
  std::vector<Word> words;    // empty without a transcript
  double duration = 0.0;      // Unit: seconds.
  std::string method;         // "alignment", "phoneme recognition", "duration model", "cues"
};

// True for the 39 ARPAbet phonemes of the CMU dictionary (no stress digits) and "SIL".
bool isPhone(std::string_view p);

// The model's pronouncing dictionary (cmudict-en-us.dict): word -> phonemes (first pronunciation).
class Dictionary {
 public:
  // Reads a CMU-format dictionary ("word PH PH ...", alternatives as "word(2)").
  static Result<Dictionary> load(const std::string& path);
  // nullptr when the word is unknown. Words are looked up in lower case.
  const std::vector<std::string>* find(std::string_view word) const;
  std::size_t size() const { return size_; }

 private:
  std::vector<std::pair<std::string, std::vector<std::string>>> entries_;  // sorted by word
  std::size_t size_ = 0;
};

// Letter-to-sound rules for words the dictionary lacks: a rough English spelling-to-phoneme guess
// (docs/lipsync.md lists the rules and their limits).
std::vector<std::string> letterToSound(std::string_view word);

// A transcript split into words (letters and apostrophes; other characters separate words; digits
// are not spoken and are reported). Each word keeps its place; `pause_after` marks punctuation
// (seconds of pause the duration model inserts: , ; : 0.2 s, . ! ? 0.45 s).
struct TranscriptWord {
  std::string text;
  SourceLoc loc;
  double pause_after = 0.0;  // Unit: seconds.
};
std::vector<TranscriptWord> splitTranscript(std::string_view text, const std::string& file_name, DiagnosticSink& sink);

// Pronunciations for the words, from the dictionary or letter-to-sound (a warning at the word).
// Words with no pronunciation at all are dropped with a warning.
struct Pronounced {
  TranscriptWord word;
  std::vector<std::string> phones;
  bool guessed = false;
};
std::vector<Pronounced> pronounce(const std::vector<TranscriptWord>& words, const Dictionary* dict, DiagnosticSink& sink);

// The text-only route: phoneme durations from Klatt's inherent durations (Klatt 1979), scaled so
// that the words come at `words_per_minute`; punctuation pauses; a short silence at both ends.
Transcription durationModel(const std::vector<Pronounced>& words, double words_per_minute);

// ---- Recognition (PocketSphinx) ----------------------------------------------------------------

struct RecognizerOptions {
  std::string model_dir = "/usr/share/pocketsphinx/model/en-us";  // en-us/, cmudict-en-us.dict, en-us-phone.lm.bin
  std::function<void(double done_seconds, double total_seconds)> progress;  // may be empty
};

// The model's files, checked: an error message naming what is missing, or "".
std::string checkModel(const RecognizerOptions& options);

// Free phoneme recognition (PocketSphinx's allphone search with the model's phonetic language
// model): phonemes with times, silence as SIL. Warnings into the sink (no speech found, ...).
Result<Transcription> recognizePhonemes(const Audio& audio, const RecognizerOptions& options, DiagnosticSink& sink);

// Forced alignment: the transcript's phonemes in order (a finite-state grammar, optional silence
// between words) against the audio. When the audio does not fit the transcript (the grammar's end
// is not reached), a warning and free recognition instead.
Result<Transcription> alignTranscript(const Audio& audio, const std::vector<Pronounced>& words,
                                      const RecognizerOptions& options, DiagnosticSink& sink);

// ---- Mouth positions (Preston Blair) -----------------------------------------------------------

enum class Position : std::uint8_t { kRest, kAI, kE, kO, kU, kEtc, kFV, kL, kMBP };
inline constexpr int kPositionCount = 9;

// The short names used in shapes files ("AI", "E", "O", "U", "etc", "FV", "L", "MBP", "rest").
std::string_view positionName(Position p);
std::optional<Position> positionFromName(std::string_view name);
// The sample head's expression for each position (samples/anim/expressions.set: pb_A_I ...).
std::string_view defaultExpression(Position p);
// Rhubarb Lip Sync's shape letter for a position (A-H, X) and back.
char rhubarbShape(Position p);
std::optional<Position> positionFromRhubarb(char shape);
// A phoneme whose position is p ("SIL" for rest): what a cue of that position stands for.
std::string_view representativePhone(Position p);
// The position of an ARPAbet phoneme (the first half of a diphthong).
Position positionOfPhone(std::string_view phone);

// A segment of the mouth track: one position over a time span.
struct MouthSegment {
  Position position = Position::kRest;
  double start = 0.0;  // Unit: seconds.
  double end = 0.0;    // Unit: seconds.
};

// One entry of the action: a position played with an envelope (paper figure 5).
struct MouthEntry {
  Position position = Position::kRest;
  double start = 0.0;     // Tst: the fade in begins. Unit: seconds.
  double fade_in = 0.0;   // Unit: seconds.
  double hold = 0.0;      // Unit: seconds.
  double fade_out = 0.0;  // Unit: seconds.
  double weight = 1.0;
};

struct CoarticulationOptions {
  double fps = 30.0;                 // the frame rate bilabials must close for. Unit: frames/s.
  double min_segment = 0.05;         // shorter segments merge into a neighbour. Unit: seconds.
  double cross_fade = 0.07;          // the longest cross-fade between neighbours. Unit: seconds.
  double anticipation = 0.12;        // lip rounding starts this early before O/U. Unit: seconds.
  // How far a bilabial's closure reaches back into a pause before it: speakers close the lips
  // before phonation begins, and the recognizer's silence model takes in the quiet start of a
  // nasal murmur (measured on espeak-ng speech: word-initial /m/ aligned 40 to 115 ms late).
  // 0 for cue files, whose timing is the other tool's. Unit: seconds.
  double pre_closure = 0.1;
};

// Phonemes to positions: diphthongs split, equal neighbours merged, very short segments merged
// into a neighbour, bilabials kept and lengthened to close for a frame.
std::vector<MouthSegment> mouthSegments(const Transcription& t, const CoarticulationOptions& options);
// Segments to envelope entries: cross-fades at every boundary, anticipated rounding, full
// bilabial closure for at least one frame.
std::vector<MouthEntry> mouthEntries(const std::vector<MouthSegment>& segments, const CoarticulationOptions& options);

// Which expression (with a coefficient) plays each position. Default: the sample head's pb_*.
struct ShapeTerm {
  std::string expression;
  double weight = 1.0;
};
struct ShapeMap {
  std::array<std::vector<ShapeTerm>, kPositionCount> terms;
  static ShapeMap defaults();
};
// Reads a shapes file ("POSITION EXPRESSION [WEIGHT]" lines; see docs/lipsync.md).
std::optional<ShapeMap> parseShapeMap(std::string_view text, const std::string& file_name, DiagnosticSink& sink);

// The action text in the paper's language (section 4.1): `Action NAME 0 DURATION 0.1` and one
// entry per position and term, `EXPR Tst Tin Tdur Tout constant W`.
std::string writeAction(const std::string& name, const std::vector<MouthEntry>& entries, const ShapeMap& shapes,
                        double duration, const std::string& header_comment);

// Cue files for other tools: Rhubarb's TSV (`0.00\tX`) and JSON (`{"mouthCues":[...]}`).
std::string writeRhubarbTsv(const std::vector<MouthSegment>& segments, double duration);
std::string writeRhubarbJson(const std::vector<MouthSegment>& segments, double duration, const std::string& sound_file);

// Cue files from other tools: Rhubarb Lip Sync's TSV (`0.00<TAB>X`) and JSON
// (`{"mouthCues":[{"start","end","value"}]}`), and plain `TIME PHONEME` lines. A cue's label is a
// Rhubarb shape (A-H, X), an ARPAbet phoneme (stress digits allowed), SIL, or a position name; each
// cue lasts until the next one.
struct Cue {
  double time = 0.0;  // Unit: seconds.
  std::string label;
  SourceLoc loc;
};
struct CueFile {
  std::vector<Cue> cues;  // in time order
  std::optional<double> end;  // JSON: the last cue's end. Unit: seconds.
};
std::optional<CueFile> parseCues(std::string_view text, const std::string& file_name, DiagnosticSink& sink);
// The cues as a transcription (a Rhubarb shape becomes a phoneme of its position). nullopt after
// an error at the cue (an unknown label, times going back).
std::optional<Transcription> transcriptionFromCues(const CueFile& cues, DiagnosticSink& sink);

}  // namespace iface::speech
