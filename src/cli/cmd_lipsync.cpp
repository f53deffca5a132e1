// iface lipsync: speech to an action over the paper's lip positions (Wey & Zuffo 2000, section 3:
// Preston Blair's eight mouth positions), from a recording, from a transcript alone, or from
// another tool's cue file. docs/lipsync.md.
#include <cctype>
#include <cmath>
#include <cstdio>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "iface/base/file_io.h"
#include "iface/base/text.h"
#include "iface/speech/speech.h"

namespace iface::cli {

namespace {

bool endsWith(const std::string& s, const std::string& suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(s[s.size() - suffix.size() + i])) != suffix[i]) return false;
  return true;
}

bool isCueFile(const std::string& path) {
  return endsWith(path, ".tsv") || endsWith(path, ".json") || endsWith(path, ".txt") || endsWith(path, ".cues");
}

// An action name of the paper's language: a letter or '_', then letters, digits or '_'.
bool validName(const std::string& n) {
  if (n.empty() || n == "Action" || n == "inf") return false;
  if (!(std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_')) return false;
  for (char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string summaryJson(const speech::Transcription& t, const std::vector<speech::MouthSegment>& segs, std::size_t entries,
                        std::size_t warnings) {
  std::string j = "{\"method\":";
  appendJsonString(j, t.method);
  j += ",\"duration\":";
  appendDouble(j, t.duration);
  j += ",\"phones\":[";
  for (std::size_t i = 0; i < t.phones.size(); ++i) {
    const speech::Phone& p = t.phones[i];
    j += i ? ",{\"phone\":" : "{\"phone\":";
    appendJsonString(j, p.phone);
    j += ",\"start\":";
    appendDouble(j, p.start);
    j += ",\"end\":";
    appendDouble(j, p.end);
    j += ",\"word\":";
    appendInt(j, p.word);
    j += "}";
  }
  j += "],\"words\":[";
  for (std::size_t i = 0; i < t.words.size(); ++i) {
    const speech::Word& w = t.words[i];
    j += i ? ",{\"text\":" : "{\"text\":";
    appendJsonString(j, w.text);
    j += ",\"start\":";
    appendDouble(j, w.start);
    j += ",\"end\":";
    appendDouble(j, w.end);
    j += w.guessed ? ",\"guessed\":true}" : ",\"guessed\":false}";
  }
  j += "],\"segments\":[";
  for (std::size_t i = 0; i < segs.size(); ++i) {
    j += i ? ",{\"position\":" : "{\"position\":";
    appendJsonString(j, std::string(speech::positionName(segs[i].position)));
    j += ",\"start\":";
    appendDouble(j, segs[i].start);
    j += ",\"end\":";
    appendDouble(j, segs[i].end);
    j += "}";
  }
  j += "],\"entries\":";
  appendInt(j, static_cast<std::int64_t>(entries));
  j += ",\"warnings\":";
  appendInt(j, static_cast<std::int64_t>(warnings));
  j += "}\n";
  return j;
}

}  // namespace

int runLipsync(int argc, char** argv) {
  std::vector<OptionSpec> opts = {
      {"--text", "-t", true, false, "FILE", "the transcript: align the recording to it (or, without a recording, time it by the duration model)"},
      {"--wpm", "", true, false, "N", "speaking rate of the duration model, words per minute (default 160)"},
      {"--output", "-o", true, false, "OUT.act", "the action file to write"},
      {"--name", "", true, false, "NAME", "the action's name (default Say)"},
      {"--cues", "", true, false, "OUT.tsv|OUT.json", "also write the mouth cues in Rhubarb Lip Sync's TSV or JSON"},
      {"--shapes", "", true, false, "FILE", "which expression plays each mouth position (default: the sample head's pb_* set)"},
      {"--fps", "", true, false, "N", "frame rate a bilabial closes for at least one frame of (default 30)"},
      {"--model", "", true, false, "DIR", "the PocketSphinx model (default /usr/share/pocketsphinx/model/en-us)"},
      {"--json", "", false, false, "", "print the phonemes, words and mouth segments as JSON on stdout"},
      {"--quiet", "-q", false, false, "", "do not print warnings"},
  };
  Args args("lipsync",
            "[SPEECH.wav | CUES.tsv|CUES.json|CUES.txt] [--text TRANSCRIPT.txt] [--wpm N] -o OUT.act [--name Say] "
            "[--cues OUT.tsv|OUT.json] [--shapes FILE]",
            "Writes an action in the paper's language over the eight Preston Blair mouth positions\n"
            "(samples/anim/expressions.set: pb_A_I ... pb_M_B_P), ready to `start NAME in lips`:\n"
            "  SPEECH.wav               phoneme recognition (PocketSphinx) of a recording (WAV, FLAC, Ogg, AIFF)\n"
            "  SPEECH.wav --text T.txt  the recording aligned to its transcript (far more accurate)\n"
            "  --text T.txt [--wpm N]   no recording: phoneme durations from a duration model\n"
            "  CUES.tsv|.json|.txt      cues of another tool: Rhubarb Lip Sync TSV/JSON or TIME PHONEME lines\n"
            "Neighbouring positions cross-fade, bilabials close for a frame, rounding is anticipated and\n"
            "very short phonemes merge (docs/lipsync.md). Progress is shown on a terminal.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (args.positionals().size() > 1) return args.usageError("expected at most one SPEECH or CUES file");
  if (!args.has("--output")) return args.usageError("-o OUT.act is required");
  std::string input = args.positionals().empty() ? "" : args.positionals()[0];
  if (input.empty() && !args.has("--text")) return args.usageError("give a recording, a cue file, or --text TRANSCRIPT");
  bool cue_input = !input.empty() && isCueFile(input);
  if (cue_input && args.has("--text")) return args.usageError("a cue file carries its own timing: --text is for recordings or alone");
  if (args.has("--wpm") && !input.empty()) return args.usageError("--wpm is for the duration model (--text without a recording)");
  std::string name = args.get("--name", "Say");
  if (!validName(name)) return args.usageError("--name needs an action name (a letter or _, then letters, digits, _)");
  double wpm = 160;
  if (args.has("--wpm")) {
    auto v = parseNumber(args.get("--wpm"));
    if (!v || !(*v >= 20 && *v <= 600)) return args.usageError("--wpm needs words per minute between 20 and 600");
    wpm = *v;
  }
  speech::CoarticulationOptions co;
  if (args.has("--fps")) {
    auto v = parseNumber(args.get("--fps"));
    if (!v || !(*v >= 1 && *v <= 1000)) return args.usageError("--fps needs frames per second between 1 and 1000");
    co.fps = *v;
  }
  std::string cues_out = args.get("--cues");
  if (!cues_out.empty() && !endsWith(cues_out, ".tsv") && !endsWith(cues_out, ".json"))
    return args.usageError("--cues writes .tsv or .json");
  bool quiet = args.has("--quiet");
  DiagnosticSink sink;
  auto fail = [&](const std::string& message) {
    printDiagnostics(sink, quiet);
    if (!message.empty()) std::fprintf(stderr, "%s\n", message.c_str());
    return kExitError;
  };

  speech::ShapeMap shapes = speech::ShapeMap::defaults();
  if (args.has("--shapes")) {
    std::string path = args.get("--shapes");
    Result<std::string> text = readFile(path);
    if (!text) return fail(path + ": error: cannot read the shapes file: " + text.error());
    auto m = speech::parseShapeMap(*text, path, sink);
    if (!m) return fail("");
    shapes = std::move(*m);
  }

  speech::RecognizerOptions ro;
  if (args.has("--model")) ro.model_dir = args.get("--model");

  // The transcript and its pronunciations.
  std::vector<speech::Pronounced> words;
  std::string text_path = args.get("--text");
  if (!text_path.empty()) {
    Result<std::string> text = readFile(text_path);
    if (!text) return fail(text_path + ": error: cannot read the transcript: " + text.error());
    std::string err = speech::checkModel(ro);
    if (!err.empty()) return fail(err);
    Result<speech::Dictionary> dict = speech::Dictionary::load(ro.model_dir + "/cmudict-en-us.dict");
    if (!dict) return fail(dict.error());
    words = speech::pronounce(speech::splitTranscript(*text, text_path, sink), &*dict, sink);
    if (words.empty() && input.empty()) return fail(text_path + ": error: the transcript has no words to speak");
  }

  speech::Transcription t;
  std::string source;
  if (cue_input) {
    Result<std::string> text = readFile(input);
    if (!text) return fail(input + ": error: cannot read the cue file: " + text.error());
    auto cues = speech::parseCues(*text, input, sink);
    if (!cues) return fail("");
    auto tr = speech::transcriptionFromCues(*cues, sink);
    if (!tr) return fail("");
    t = std::move(*tr);
    source = input + " (cues)";
    co.pre_closure = 0;  // the cues' timing is the other tool's
  } else if (input.empty()) {
    t = speech::durationModel(words, wpm);
    source = text_path + " (duration model, " + formatDouble(wpm) + " words per minute)";
  } else {
    std::string err = speech::checkModel(ro);
    if (!err.empty()) return fail(err);
    Result<speech::Audio> audio = speech::loadAudio(input, sink);
    if (!audio) return fail(audio.error());
    // Progress on a terminal for recordings longer than a few seconds. Unit: seconds.
    constexpr double kProgressAfter = 5.0;
    std::unique_ptr<Progress> progress;
    if (audio->seconds > kProgressAfter) {
      progress = std::make_unique<Progress>("lipsync", "seconds of audio", static_cast<std::size_t>(std::ceil(audio->seconds)));
      ro.progress = [&progress](double done, double) { progress->step(static_cast<std::size_t>(done)); };
    }
    Result<speech::Transcription> tr = text_path.empty() ? speech::recognizePhonemes(*audio, ro, sink)
                                                         : speech::alignTranscript(*audio, words, ro, sink);
    progress.reset();
    if (!tr) return fail(tr.error());
    t = std::move(*tr);
    source = input + (text_path.empty() ? " (phoneme recognition)" : " (aligned to " + text_path + ")");
  }

  std::vector<speech::MouthSegment> segs = speech::mouthSegments(t, co);
  std::vector<speech::MouthEntry> entries = speech::mouthEntries(segs, co);
  std::size_t n_phones = 0;
  for (const speech::Phone& p : t.phones) n_phones += p.phone != "SIL";
  std::string header = "# Lip sync of " + source + ", written by iface lipsync: " + std::to_string(n_phones) +
                       " phonemes, " + std::to_string(entries.size()) + " mouth entries.\n";
  if (!input.empty() && !cue_input)
    header += "# Play it with its sound:  at TIME start " + name + " in lips sound " + input + "\n";
  std::string action = speech::writeAction(name, entries, shapes, t.duration, header);
  std::string cue_text;
  if (!cues_out.empty())
    cue_text = endsWith(cues_out, ".json") ? speech::writeRhubarbJson(segs, t.duration, cue_input ? "" : input)
                                           : speech::writeRhubarbTsv(segs, t.duration);
  printDiagnostics(sink, quiet);
  if (!writeOutput(args.get("--output"), action, "lipsync")) return kExitError;
  if (!cue_text.empty() && !writeOutput(cues_out, cue_text, "lipsync")) return kExitError;
  if (args.has("--json")) std::fputs(summaryJson(t, segs, entries.size(), sink.warningCount()).c_str(), stdout);
  if (!quiet)
    std::fprintf(stderr, "iface lipsync: %s, %.2f s: %zu phonemes%s -> %zu mouth entries -> %s\n", t.method.c_str(), t.duration,
                 n_phones, t.words.empty() ? "" : (", " + std::to_string(t.words.size()) + " words").c_str(), entries.size(),
                 args.get("--output").c_str());
  return kExitOk;
}

}  // namespace iface::cli
