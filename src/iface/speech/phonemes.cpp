// Phonemes: the CMU dictionary, letter-to-sound rules, transcripts, the text-only duration model
// and the phoneme -> Preston Blair position table.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string_view>

#include "iface/base/file_io.h"
#include "iface/base/text.h"
#include "iface/speech/speech.h"

namespace iface::speech {

namespace {

// The 39 phonemes of the CMU Pronouncing Dictionary (ARPAbet without stress), in its order.
constexpr std::string_view kPhones[] = {"AA", "AE", "AH", "AO", "AW", "AY", "B",  "CH", "D",  "DH",
                                        "EH", "ER", "EY", "F",  "G",  "HH", "IH", "IY", "JH", "K",
                                        "L",  "M",  "N",  "NG", "OW", "OY", "P",  "R",  "S",  "SH",
                                        "T",  "TH", "UH", "UW", "V",  "W",  "Y",  "Z",  "ZH"};

// Inherent durations of Klatt (1979), "Synthesis by rule of segmental durations in English
// sentences" (table of INHDUR, stressed vowels and prevocalic consonants). Unit: milliseconds.
struct KlattDuration {
  std::string_view phone;
  double ms;
};
constexpr KlattDuration kKlatt[] = {
    {"AA", 240}, {"AE", 230}, {"AH", 140}, {"AO", 240}, {"AW", 260}, {"AY", 250}, {"B", 85},   {"CH", 70},
    {"D", 75},   {"DH", 50},  {"EH", 150}, {"ER", 180}, {"EY", 190}, {"F", 100},  {"G", 80},   {"HH", 80},
    {"IH", 135}, {"IY", 155}, {"JH", 70},  {"K", 80},   {"L", 80},   {"M", 70},   {"N", 60},   {"NG", 95},
    {"OW", 220}, {"OY", 280}, {"P", 90},   {"R", 80},   {"S", 105},  {"SH", 105}, {"T", 75},   {"TH", 90},
    {"UH", 160}, {"UW", 210}, {"V", 60},   {"W", 80},   {"Y", 80},   {"Z", 75},   {"ZH", 70}};

double klattSeconds(std::string_view p) {
  for (const KlattDuration& k : kKlatt)
    if (k.phone == p) return k.ms / 1000.0;
  return 0.08;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool isVowelLetter(char c) { return c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u'; }

}  // namespace

bool isPhone(std::string_view p) {
  if (p == "SIL") return true;
  return std::find(std::begin(kPhones), std::end(kPhones), p) != std::end(kPhones);
}

// ---- Dictionary --------------------------------------------------------------------------------

Result<Dictionary> Dictionary::load(const std::string& path) {
  Result<std::string> text = readFile(path);
  if (!text) return Result<Dictionary>::failure(path + ": error: cannot read the pronouncing dictionary: " + text.error());
  Dictionary d;
  std::string_view all(*text);
  std::size_t pos = 0;
  while (pos < all.size()) {
    std::size_t eol = all.find('\n', pos);
    if (eol == std::string_view::npos) eol = all.size();
    std::string_view line = all.substr(pos, eol - pos);
    pos = eol + 1;
    std::size_t sp = line.find_first_of(" \t");
    if (sp == std::string_view::npos || sp == 0) continue;
    std::string_view word = line.substr(0, sp);
    if (word.find('(') != std::string_view::npos) continue;  // alternatives "word(2)": the first is kept
    std::vector<std::string> phones;
    std::size_t i = sp;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
      if (j > i) {
        std::string ph(line.substr(i, j - i));
        while (!ph.empty() && std::isdigit(static_cast<unsigned char>(ph.back()))) ph.pop_back();
        if (isPhone(ph)) phones.push_back(ph);
      }
      i = j;
    }
    if (!phones.empty()) d.entries_.emplace_back(lower(word), std::move(phones));
  }
  std::stable_sort(d.entries_.begin(), d.entries_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  d.size_ = d.entries_.size();
  if (d.size_ == 0) return Result<Dictionary>::failure(path + ": error: no pronunciations in the dictionary");
  return d;
}

const std::vector<std::string>* Dictionary::find(std::string_view word) const {
  std::string w = lower(word);
  auto it = std::lower_bound(entries_.begin(), entries_.end(), w, [](const auto& e, const std::string& k) { return e.first < k; });
  if (it == entries_.end() || it->first != w) return nullptr;
  return &it->second;
}

// ---- Letter to sound ---------------------------------------------------------------------------

// A small rule set in the spirit of the NRL rules (Elovitz, Johnson, McHugh & Shore 1976,
// "Letter-to-sound rules for automatic translation of English text to phonetics"): the longest
// matching letter group wins; a silent final e lengthens the vowel before a single consonant.
std::vector<std::string> letterToSound(std::string_view word_in) {
  std::string w;
  for (char c : word_in)
    if (std::isalpha(static_cast<unsigned char>(c))) w += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  std::vector<std::string> out;
  if (w.empty()) return out;
  // Magic e: "name", "time", "home", "cute": vowel + one consonant + final e.
  bool magic_e = w.size() >= 3 && w.back() == 'e' && !isVowelLetter(w[w.size() - 2]) && isVowelLetter(w[w.size() - 3]);
  std::size_t magic_vowel = magic_e ? w.size() - 3 : std::string::npos;
  std::size_t n = w.size();
  if (w.size() > 2 && w.back() == 'e' && !isVowelLetter(w[w.size() - 2])) n = w.size() - 1;  // final e is silent
  struct Rule {
    std::string_view letters;
    std::string_view phones;  // space-separated
  };
  static constexpr Rule kRules[] = {
      {"tion", "SH AH N"}, {"sion", "ZH AH N"}, {"ough", "AO"}, {"augh", "AO"}, {"eigh", "EY"}, {"tch", "CH"},
      {"igh", "AY"},       {"sch", "S K"},      {"dge", "JH"},  {"ck", "K"},    {"ch", "CH"},   {"sh", "SH"},
      {"th", "TH"},        {"ph", "F"},         {"wh", "W"},    {"qu", "K W"},  {"ng", "NG"},   {"gh", ""},
      {"ee", "IY"},        {"ea", "IY"},        {"oo", "UW"},   {"ou", "AW"},   {"ow", "OW"},   {"oi", "OY"},
      {"oy", "OY"},        {"ai", "EY"},        {"ay", "EY"},   {"au", "AO"},   {"aw", "AO"},   {"ie", "IY"},
      {"ei", "EY"},        {"oa", "OW"},        {"ue", "UW"},   {"ew", "UW"},   {"er", "ER"},   {"ir", "ER"},
      {"ur", "ER"},        {"ar", "AA R"},      {"or", "AO R"}, {"x", "K S"},   {"a", "AE"},    {"e", "EH"},
      {"i", "IH"},         {"o", "AA"},         {"u", "AH"},    {"b", "B"},     {"d", "D"},     {"f", "F"},
      {"h", "HH"},         {"j", "JH"},         {"k", "K"},     {"l", "L"},     {"m", "M"},     {"n", "N"},
      {"p", "P"},          {"r", "R"},          {"s", "S"},     {"t", "T"},     {"v", "V"},     {"w", "W"},
      {"z", "Z"}};
  auto emit = [&](std::string_view phones) {
    std::size_t i = 0;
    while (i < phones.size()) {
      std::size_t j = phones.find(' ', i);
      if (j == std::string_view::npos) j = phones.size();
      if (j > i) {
        std::string p(phones.substr(i, j - i));
        if (out.empty() || out.back() != p) out.push_back(p);  // doubled letters sound once
      }
      i = j + 1;
    }
  };
  std::size_t i = 0;
  if (w.rfind("kn", 0) == 0 || w.rfind("wr", 0) == 0) i = 1;  // silent k, w
  while (i < n) {
    char c = w[i];
    char next = i + 1 < w.size() ? w[i + 1] : '\0';
    if (i == magic_vowel) {
      static constexpr std::string_view kLong[] = {"EY", "IY", "AY", "OW", "UW"};  // a e i o u
      std::string_view vowels = "aeiou";
      emit(kLong[vowels.find(c)]);
      ++i;
      continue;
    }
    if (c == 'c') {
      emit(next == 'e' || next == 'i' || next == 'y' ? "S" : "K");
      ++i;
      continue;
    }
    if (c == 'g' && next != 'h') {
      emit(next == 'e' || next == 'i' || next == 'y' ? "JH" : "G");
      ++i;
      continue;
    }
    if (c == 'y') {
      emit(i == 0 ? "Y" : (i + 1 == n && n <= 3) ? "AY" : "IY");
      ++i;
      continue;
    }
    if (c == 's' && i > 0 && i + 1 < n && isVowelLetter(w[i - 1]) && isVowelLetter(next)) {
      emit("Z");  // "rose", "music"
      ++i;
      continue;
    }
    bool matched = false;
    for (const Rule& r : kRules) {
      if (w.compare(i, r.letters.size(), r.letters) == 0 && i + r.letters.size() <= w.size()) {
        emit(r.phones);
        i += r.letters.size();
        matched = true;
        break;
      }
    }
    if (!matched) ++i;
  }
  return out;
}

// ---- Transcripts -------------------------------------------------------------------------------

std::vector<TranscriptWord> splitTranscript(std::string_view text, const std::string& file_name, DiagnosticSink& sink) {
  std::vector<TranscriptWord> words;
  FileId file = internFileName(file_name);
  std::uint32_t line = 1, col = 1;
  std::size_t i = 0;
  auto advance = [&](std::size_t k) {
    for (std::size_t e = i + k; i < e; ++i) {
      unsigned char c = static_cast<unsigned char>(text[i]);
      if (c == '\n') {
        ++line;
        col = 1;
      } else if ((c & 0xC0) != 0x80) {
        ++col;
      }
    }
  };
  bool warned_digits = false;
  while (i < text.size()) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (std::isalpha(c) || (c == '\'' && i + 1 < text.size() && std::isalpha(static_cast<unsigned char>(text[i + 1])))) {
      SourceLoc loc{file, line, col};
      std::size_t j = i;
      while (j < text.size() && (std::isalpha(static_cast<unsigned char>(text[j])) || text[j] == '\'' || text[j] == '-'))
        ++j;
      while (j > i && (text[j - 1] == '-' || text[j - 1] == '\'')) --j;
      // Hyphenated words are spoken as their parts.
      std::string_view token = text.substr(i, j - i);
      std::size_t part = 0;
      std::uint32_t part_col = col;
      while (part <= token.size()) {
        std::size_t dash = token.find('-', part);
        if (dash == std::string_view::npos) dash = token.size();
        if (dash > part) words.push_back({lower(token.substr(part, dash - part)), SourceLoc{file, loc.line, part_col}, 0.0});
        part_col += static_cast<std::uint32_t>(dash - part + 1);
        part = dash + 1;
      }
      advance(j - i);
      continue;
    }
    if (std::isdigit(c)) {
      if (!warned_digits)
        sink.warning(SourceLoc{file, line, col}, "numbers are not spoken: write them as words (\"ten\", not \"10\")");
      warned_digits = true;
    }
    if (!words.empty()) {
      // Pauses at punctuation, after Klatt (1979): a clause boundary lengthens and pauses.
      // Unit: seconds.
      if (c == ',' || c == ';' || c == ':') words.back().pause_after = std::max(words.back().pause_after, 0.2);
      if (c == '.' || c == '!' || c == '?') words.back().pause_after = std::max(words.back().pause_after, 0.45);
    }
    advance(1);
  }
  return words;
}

std::vector<Pronounced> pronounce(const std::vector<TranscriptWord>& words, const Dictionary* dict, DiagnosticSink& sink) {
  std::vector<Pronounced> out;
  for (const TranscriptWord& w : words) {
    Pronounced p;
    p.word = w;
    const std::vector<std::string>* found = dict ? dict->find(w.text) : nullptr;
    if (!found && w.text.size() > 2 && w.text.compare(w.text.size() - 2, 2, "'s") == 0) {
      // "mother's" = "mother" + Z.
      if (const auto* base = dict ? dict->find(w.text.substr(0, w.text.size() - 2)) : nullptr) {
        p.phones = *base;
        p.phones.push_back("Z");
      }
    }
    if (found) p.phones = *found;
    if (p.phones.empty()) {
      p.phones = letterToSound(w.text);
      p.guessed = true;
      if (p.phones.empty()) {
        sink.warning(w.loc, "'" + w.text + "' has no pronunciation; it is left out");
        continue;
      }
      std::string guess;
      for (const std::string& ph : p.phones) guess += (guess.empty() ? "" : " ") + ph;
      sink.warning(w.loc, "'" + w.text + "' is not in the pronouncing dictionary; letter-to-sound rules guess " + guess);
    }
    out.push_back(std::move(p));
  }
  return out;
}

// ---- The duration model ------------------------------------------------------------------------

Transcription durationModel(const std::vector<Pronounced>& words, double words_per_minute) {
  // Silence before the first and after the last word. Unit: seconds.
  constexpr double kLead = 0.2;
  Transcription t;
  t.method = "duration model";
  double inherent = 0, pauses = 0;
  for (const Pronounced& w : words) {
    for (const std::string& p : w.phones) inherent += klattSeconds(p);
    pauses += w.word.pause_after;
  }
  // The speaking time the rate asks for, without the pauses; Klatt's durations scaled to fit it.
  // The scale stays within [0.4, 2.5] of Klatt's (durations cannot shrink or stretch without bound).
  double speaking = words.size() * 60.0 / std::max(1.0, words_per_minute);
  double scale = inherent > 0 ? std::clamp(speaking / inherent, 0.4, 2.5) : 1.0;
  double time = kLead;
  for (std::size_t wi = 0; wi < words.size(); ++wi) {
    const Pronounced& w = words[wi];
    Word word{w.word.text, time, time, w.guessed, w.word.loc};
    for (const std::string& p : w.phones) {
      double d = klattSeconds(p) * scale;
      t.phones.push_back({p, time, time + d, static_cast<int>(wi)});
      time += d;
    }
    word.end = time;
    t.words.push_back(word);
    if (w.word.pause_after > 0) {
      t.phones.push_back({"SIL", time, time + w.word.pause_after, -1});
      time += w.word.pause_after;
    }
  }
  t.duration = time + kLead;
  return t;
}

// ---- Positions ---------------------------------------------------------------------------------

namespace {
struct PositionInfo {
  Position position;
  std::string_view name;
  std::string_view expression;
  char rhubarb;
  std::string_view representative;  // a phoneme of the position (cue import)
};
// Rhubarb Lip Sync's shapes (its README): A closed (M B P), B slightly open with clenched teeth
// (most consonants), C open (EH AE), D wide open (AA), E slightly rounded (AO ER), F puckered
// (UW OW W), G upper teeth on the lower lip (F V), H the tongue raised (L), X idle.
constexpr PositionInfo kPositions[] = {
    {Position::kRest, "rest", "rest", 'X', "SIL"},
    {Position::kAI, "AI", "pb_A_I", 'D', "AA"},
    {Position::kE, "E", "pb_E", 'C', "EH"},
    {Position::kO, "O", "pb_O", 'E', "AO"},
    {Position::kU, "U", "pb_U", 'F', "UW"},
    {Position::kEtc, "etc", "pb_C_D_G_K_N_R_S_TH_Y_Z", 'B', "K"},
    {Position::kFV, "FV", "pb_F_V", 'G', "F"},
    {Position::kL, "L", "pb_L_TH", 'H', "L"},
    {Position::kMBP, "MBP", "pb_M_B_P", 'A', "M"},
};
}  // namespace

std::string_view positionName(Position p) { return kPositions[static_cast<int>(p)].name; }
std::string_view defaultExpression(Position p) { return kPositions[static_cast<int>(p)].expression; }
char rhubarbShape(Position p) { return kPositions[static_cast<int>(p)].rhubarb; }

std::optional<Position> positionFromName(std::string_view name) {
  for (const PositionInfo& i : kPositions)
    if (i.name == name || i.expression == name) return i.position;
  return std::nullopt;
}

std::optional<Position> positionFromRhubarb(char shape) {
  for (const PositionInfo& i : kPositions)
    if (i.rhubarb == shape) return i.position;
  return std::nullopt;
}

std::string_view representativePhone(Position p) { return kPositions[static_cast<int>(p)].representative; }

// Preston Blair's chart as the animation literature applies it to ARPAbet (Blair 1994, "Cartoon
// Animation", p. 186; the same grouping as Papagayo's and Rhubarb's tables): open vowels A/I,
// front vowels E, back rounded O and U (W rounds like U), lip-teeth F/V, tongue L and the
// interdental TH/DH, closed M/B/P, and every other consonant the catch-all C D G K N R S TH Y Z.
Position positionOfPhone(std::string_view p) {
  static constexpr std::pair<std::string_view, Position> kTable[] = {
      {"AA", Position::kAI}, {"AE", Position::kAI}, {"AH", Position::kAI}, {"AY", Position::kAI}, {"IH", Position::kAI},
      {"AW", Position::kAI}, {"EH", Position::kE},  {"EY", Position::kE},  {"IY", Position::kE},  {"ER", Position::kE},
      {"AO", Position::kO},  {"OW", Position::kO},  {"OY", Position::kO},  {"UH", Position::kU},  {"UW", Position::kU},
      {"W", Position::kU},   {"F", Position::kFV},  {"V", Position::kFV},  {"L", Position::kL},   {"TH", Position::kL},
      {"DH", Position::kL},  {"M", Position::kMBP}, {"B", Position::kMBP}, {"P", Position::kMBP}, {"SIL", Position::kRest},
  };
  for (const auto& [ph, pos] : kTable)
    if (ph == p) return pos;
  return isPhone(p) ? Position::kEtc : Position::kRest;
}

}  // namespace iface::speech
