// From timed phonemes to the paper's lips action: Preston Blair positions with coarticulation
// (docs/lipsync.md has the rules and their sources), and cue files in and out.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "iface/base/text.h"
#include "iface/speech/speech.h"

namespace iface::speech {

namespace {

bool isVowelPosition(Position p) { return p == Position::kAI || p == Position::kE || p == Position::kO || p == Position::kU; }
bool isRounded(Position p) { return p == Position::kO || p == Position::kU; }

// Diphthongs move between two positions: the first part takes this share of the phoneme
// (the onset dominates in English diphthongs; Peterson & Lehiste 1960 measured the onset
// steady state at about half to two thirds of the duration).
constexpr double kDiphthongOnset = 0.6;

struct Diphthong {
  std::string_view phone;
  Position first, second;
};
constexpr Diphthong kDiphthongs[] = {
    {"AW", Position::kAI, Position::kU}, {"AY", Position::kAI, Position::kE}, {"OW", Position::kO, Position::kU},
    {"OY", Position::kO, Position::kE},
};

// Shortest hold of a bilabial closure on top of one frame, so that rounding to the written
// precision never takes the closure below a frame. Unit: seconds.
constexpr double kClosureMargin = 0.002;
// A neighbour never shrinks below this when a bilabial is lengthened. Unit: seconds.
constexpr double kMinNeighbour = 0.02;
// Precision of the times written into the action. Unit: seconds.
constexpr double kTimeStep = 0.0001;

double roundTime(double t) { return std::round(t / kTimeStep) * kTimeStep; }

// A time as written: at most four decimals (kTimeStep), no trailing zeros.
void appendTime(std::string& out, double t) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4f", roundTime(t) + 0.0);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

void mergeEqual(std::vector<MouthSegment>& s) {
  std::vector<MouthSegment> out;
  for (const MouthSegment& m : s) {
    if (m.end <= m.start) continue;
    if (!out.empty() && out.back().position == m.position) out.back().end = m.end;
    else out.push_back(m);
  }
  s = std::move(out);
}

}  // namespace

std::vector<MouthSegment> mouthSegments(const Transcription& t, const CoarticulationOptions& o) {
  std::vector<MouthSegment> s;
  for (const Phone& p : t.phones) {
    auto d = std::find_if(std::begin(kDiphthongs), std::end(kDiphthongs), [&](const Diphthong& x) { return x.phone == p.phone; });
    if (d != std::end(kDiphthongs)) {
      double mid = p.start + (p.end - p.start) * kDiphthongOnset;
      s.push_back({d->first, p.start, mid});
      s.push_back({d->second, mid, p.end});
    } else {
      s.push_back({positionOfPhone(p.phone), p.start, p.end});
    }
  }
  mergeEqual(s);
  // Very short segments merge into a neighbour (rule 3): the shortest first, into the neighbour
  // that is speech rather than rest, else the longer one. Bilabials never merge away.
  for (;;) {
    std::size_t best = s.size();
    for (std::size_t i = 0; i < s.size(); ++i) {
      double len = s[i].end - s[i].start;
      if (len >= o.min_segment || s[i].position == Position::kMBP || s.size() < 2) continue;
      if (best == s.size() || len < s[best].end - s[best].start) best = i;
    }
    if (best == s.size()) break;
    bool has_prev = best > 0, has_next = best + 1 < s.size();
    bool into_prev;
    if (!has_next) into_prev = true;
    else if (!has_prev) into_prev = false;
    else {
      const MouthSegment& a = s[best - 1];
      const MouthSegment& b = s[best + 1];
      bool a_rest = a.position == Position::kRest, b_rest = b.position == Position::kRest;
      if (a_rest != b_rest) into_prev = !a_rest;
      else if ((a.position == Position::kMBP) != (b.position == Position::kMBP)) into_prev = b.position == Position::kMBP;
      else into_prev = (a.end - a.start) >= (b.end - b.start);
    }
    if (into_prev) s[best - 1].end = s[best].end;
    else s[best + 1].start = s[best].start;
    s.erase(s.begin() + static_cast<std::ptrdiff_t>(best));
    mergeEqual(s);
  }
  // Bilabials close for at least a frame (rule 2): lengthen them, taking time from both sides.
  double need = 1.0 / o.fps + kClosureMargin;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].position != Position::kMBP) continue;
    double missing = need - (s[i].end - s[i].start);
    if (missing <= 0) continue;
    double room_l = i > 0 ? std::max(0.0, (s[i - 1].end - s[i - 1].start) - kMinNeighbour) : s[i].start;
    double room_r = i + 1 < s.size() ? std::max(0.0, (s[i + 1].end - s[i + 1].start) - kMinNeighbour) : missing;
    double take_l = std::min(room_l, missing / 2), take_r = std::min(room_r, missing - take_l);
    take_l = std::min(room_l, missing - take_r);
    s[i].start -= take_l;
    s[i].end += take_r;
    if (i > 0) s[i - 1].end = s[i].start;
    if (i + 1 < s.size()) s[i + 1].start = s[i].end;
  }
  // After a pause the lips are already closed for a bilabial (rule 2b): the closure reaches back
  // into the rest by up to `pre_closure`, leaving the rest at least half its length.
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i].position != Position::kMBP || s[i - 1].position != Position::kRest) continue;
    double back = std::min(o.pre_closure, (s[i - 1].end - s[i - 1].start) / 2);
    s[i].start -= back;
    s[i - 1].end = s[i].start;
  }
  if (!s.empty()) s.front().start = std::max(0.0, s.front().start);
  return s;
}

std::vector<MouthEntry> mouthEntries(const std::vector<MouthSegment>& s, const CoarticulationOptions& o) {
  // The cross-fade at each boundary k (between s[k-1] and s[k]; boundary 0 is s[0].start and
  // boundary n is s[n-1].end) is centred on the boundary (rule 1), at most as long as either
  // segment (so half of it lies inside each), except next to a bilabial: there it lies wholly
  // in the neighbour, so that the lips are closed over the whole bilabial (rule 2), and takes at
  // most half the neighbour.
  const std::size_t n = s.size();
  auto isMbp = [&](std::size_t i) { return i < n && s[i].position == Position::kMBP; };
  std::vector<double> fade(n + 1, o.cross_fade), shift(n + 1, 0.0);
  for (std::size_t k = 0; k <= n; ++k) {
    bool entering = isMbp(k), leaving = k > 0 && isMbp(k - 1);
    double left = k > 0 ? s[k - 1].end - s[k - 1].start : o.cross_fade;
    double right = k < n ? s[k].end - s[k].start : o.cross_fade;
    if (entering) {
      fade[k] = std::min(fade[k], left / 2);
      shift[k] = -fade[k] / 2;
    } else if (leaving) {
      fade[k] = std::min(fade[k], right / 2);
      shift[k] = fade[k] / 2;
    } else {
      fade[k] = std::min({fade[k], left, right});
    }
  }
  std::vector<MouthEntry> out;
  for (std::size_t i = 0; i < n; ++i) {
    if (s[i].position == Position::kRest) continue;
    MouthEntry e;
    e.position = s[i].position;
    double in_begin = s[i].start + shift[i] - fade[i] / 2, in_end = s[i].start + shift[i] + fade[i] / 2;
    double out_begin = s[i].end + shift[i + 1] - fade[i + 1] / 2, out_end = s[i].end + shift[i + 1] + fade[i + 1] / 2;
    // Anticipated rounding (rule 4): O and U begin to round while the consonants before them are
    // spoken, up to `anticipation` earlier, never reaching back into the previous vowel nor into
    // a bilabial's closure.
    if (isRounded(e.position)) {
      double earliest = s[i].start - o.anticipation;
      for (std::size_t j = i; j-- > 0;) {
        if (isVowelPosition(s[j].position) || s[j].position == Position::kMBP) {
          earliest = std::max(earliest, s[j].end);
          break;
        }
        if (s[j].start <= earliest) break;
      }
      in_begin = std::min(in_begin, std::max(0.0, earliest));
    }
    in_begin = std::max(0.0, in_begin);
    // Written times are rounded; the closure is checked on the rounded values.
    in_begin = roundTime(in_begin);
    in_end = roundTime(std::max(in_end, in_begin));
    out_begin = roundTime(std::max(out_begin, in_end));
    out_end = roundTime(std::max(out_end, out_begin));
    e.start = in_begin;
    e.fade_in = in_end - in_begin;
    e.hold = out_begin - in_end;
    e.fade_out = out_end - out_begin;
    out.push_back(e);
  }
  return out;
}

ShapeMap ShapeMap::defaults() {
  ShapeMap m;
  for (int p = 1; p < kPositionCount; ++p) m.terms[p].push_back({std::string(defaultExpression(Position(p))), 1.0});
  return m;
}

std::optional<ShapeMap> parseShapeMap(std::string_view text, const std::string& file_name, DiagnosticSink& sink) {
  ShapeMap m;
  FileId file = internFileName(file_name);
  std::array<bool, kPositionCount> seen{};
  bool ok = true;
  std::uint32_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    // Tokens with their columns.
    std::vector<std::pair<std::string, std::uint32_t>> tok;
    for (std::size_t i = 0; i < line.size();) {
      if (std::isspace(static_cast<unsigned char>(line[i])) || line[i] == '=' || line[i] == ',') {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j])) && line[j] != '=' && line[j] != ',') ++j;
      tok.emplace_back(std::string(line.substr(i, j - i)), static_cast<std::uint32_t>(i + 1));
      i = j;
    }
    if (tok.empty()) continue;
    std::optional<Position> p = positionFromName(tok[0].first);
    if (!p) {
      sink.error({file, line_no, tok[0].second},
                 "unknown mouth position '" + tok[0].first + "': expected AI, E, O, U, etc, FV, L, MBP or rest");
      ok = false;
      continue;
    }
    if (tok.size() < 2) {
      sink.error({file, line_no, tok[0].second}, "expected an expression name after '" + tok[0].first + "'");
      ok = false;
      continue;
    }
    int pi = static_cast<int>(*p);
    if (*p == Position::kRest) {
      sink.warning({file, line_no, tok[0].second}, "'rest' is the face with no lip entry; its expression is not used");
      continue;
    }
    // EXPR [WEIGHT] [EXPR [WEIGHT]] ...
    for (std::size_t i = 1; i < tok.size(); ++i) {
      ShapeTerm term{tok[i].first, 1.0};
      if (std::isdigit(static_cast<unsigned char>(term.expression[0])) || term.expression[0] == '-' || term.expression[0] == '.') {
        sink.error({file, line_no, tok[i].second}, "expected an expression name, found the number " + term.expression);
        ok = false;
        break;
      }
      if (i + 1 < tok.size()) {
        const std::string& w = tok[i + 1].first;
        char* endp = nullptr;
        double v = std::strtod(w.c_str(), &endp);
        if (endp && *endp == '\0' && !w.empty()) {
          if (!std::isfinite(v)) {
            sink.error({file, line_no, tok[i + 1].second}, "the weight must be finite");
            ok = false;
          }
          term.weight = v;
          ++i;
        }
      }
      m.terms[pi].push_back(term);
    }
    seen[pi] = true;
  }
  if (!ok) return std::nullopt;
  for (int p = 1; p < kPositionCount; ++p)
    if (!seen[p])
      sink.warning({file, 0, 0}, file_name + ": the position " + std::string(positionName(Position(p))) +
                                     " has no expression: the mouth keeps still where it is spoken");
  return m;
}

std::string writeAction(const std::string& name, const std::vector<MouthEntry>& entries, const ShapeMap& shapes,
                        double duration, const std::string& header_comment) {
  std::string out = header_comment;
  // The action's own envelope: no fade in (the first entry fades in by itself), held for the
  // recording, and a 0.1 s fade out when it is stopped early. Unit: seconds.
  out += "Action " + name + " 0 ";
  appendTime(out, duration);
  out += " 0.1\n";
  std::size_t width = 0;
  for (const auto& terms : shapes.terms)
    for (const ShapeTerm& t : terms) width = std::max(width, t.expression.size());
  for (const MouthEntry& e : entries) {
    for (const ShapeTerm& t : shapes.terms[static_cast<int>(e.position)]) {
      out += t.expression;
      out.append(width + 1 - t.expression.size(), ' ');
      for (double v : {e.start, e.fade_in, e.hold, e.fade_out}) {
        appendTime(out, v);
        out += ' ';
      }
      out += "constant ";
      appendDouble(out, t.weight * e.weight);
      out += '\n';
    }
  }
  return out;
}

std::string writeRhubarbTsv(const std::vector<MouthSegment>& segments, double duration) {
  std::string out;
  char last = 0;
  auto cue = [&](double t, char shape) {
    if (shape == last) return;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f\t%c\n", t, shape);
    out += buf;
    last = shape;
  };
  if (segments.empty() || segments.front().start > 0) cue(0, 'X');
  for (const MouthSegment& s : segments) cue(s.start, rhubarbShape(s.position));
  last = 0;
  cue(duration, 'X');
  return out;
}

std::string writeRhubarbJson(const std::vector<MouthSegment>& segments, double duration, const std::string& sound_file) {
  nlohmann::ordered_json j;
  j["metadata"]["soundFile"] = sound_file;
  j["metadata"]["duration"] = std::round(duration * 1000) / 1000;
  nlohmann::ordered_json cues = nlohmann::ordered_json::array();
  for (const MouthSegment& s : segments) {
    std::string v(1, rhubarbShape(s.position));
    if (!cues.empty() && cues.back()["value"] == v) {
      cues.back()["end"] = std::round(s.end * 1000) / 1000;
      continue;
    }
    cues.push_back({{"start", std::round(s.start * 1000) / 1000}, {"end", std::round(s.end * 1000) / 1000}, {"value", v}});
  }
  j["mouthCues"] = cues;
  return j.dump(2) + "\n";
}

// ---- Cue files in ------------------------------------------------------------------------------

namespace {

// 1-based line and column of a byte offset.
SourceLoc locOf(std::string_view text, std::size_t offset, FileId file) {
  SourceLoc l{file, 1, 1};
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++l.line;
      l.col = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++l.col;
    }
  }
  return l;
}

}  // namespace

std::optional<CueFile> parseCues(std::string_view text, const std::string& file_name, DiagnosticSink& sink) {
  FileId file = internFileName(file_name);
  CueFile out;
  std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string_view::npos) {
    sink.error({file, 1, 1}, "the cue file is empty");
    return std::nullopt;
  }
  if (text[first] == '{') {
    // Rhubarb's JSON: {"metadata": {...}, "mouthCues": [{"start": S, "end": E, "value": "X"}, ...]}.
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) {
      // Find the place: parse again with exceptions to learn the byte offset.
      std::size_t at = 0;
      try {
        nlohmann::json again = nlohmann::json::parse(text);
        at = again.size();  // not reached: the text was found invalid above
      } catch (const nlohmann::json::parse_error& e) {
        at = e.byte > 0 ? e.byte - 1 : 0;
      }
      sink.error(locOf(text, at, file), "not valid JSON");
      return std::nullopt;
    }
    if (!j.is_object() || !j.contains("mouthCues") || !j["mouthCues"].is_array()) {
      sink.error(locOf(text, first, file), "expected Rhubarb's JSON: an object with a \"mouthCues\" array");
      return std::nullopt;
    }
    std::size_t search_from = first;
    for (const auto& c : j["mouthCues"]) {
      // Diagnostics point at the cue's "start" key (found by text search, in order).
      std::size_t at = text.find("\"start\"", search_from);
      if (at == std::string_view::npos) at = search_from;
      else search_from = at + 1;
      SourceLoc loc = locOf(text, at, file);
      if (!c.is_object() || !c.contains("start") || !c["start"].is_number() || !c.contains("value") || !c["value"].is_string()) {
        sink.error(loc, "a mouth cue needs a numeric \"start\" and a string \"value\"");
        return std::nullopt;
      }
      out.cues.push_back({c["start"].get<double>(), c["value"].get<std::string>(), loc});
      if (c.contains("end") && c["end"].is_number()) out.end = c["end"].get<double>();
    }
    return out;
  }
  // TSV / plain: `TIME LABEL` per line; `#` comments.
  std::uint32_t line_no = 0;
  std::size_t pos = 0;
  bool ok = true;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    std::size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string_view::npos) continue;
    std::size_t b = line.find_first_of(" \t\r", a);
    if (b == std::string_view::npos) {
      sink.error({file, line_no, static_cast<std::uint32_t>(a + 1)}, "expected TIME LABEL (seconds, then a shape or phoneme)");
      ok = false;
      continue;
    }
    std::string num(line.substr(a, b - a));
    char* endp = nullptr;
    double t = std::strtod(num.c_str(), &endp);
    if (!endp || *endp != '\0' || !std::isfinite(t) || t < 0) {
      sink.error({file, line_no, static_cast<std::uint32_t>(a + 1)}, "expected a time in seconds >= 0, found '" + num + "'");
      ok = false;
      continue;
    }
    std::size_t c = line.find_first_not_of(" \t\r", b);
    if (c == std::string_view::npos) {
      sink.error({file, line_no, static_cast<std::uint32_t>(b + 1)}, "expected a shape or phoneme after the time");
      ok = false;
      continue;
    }
    std::size_t d = line.find_first_of(" \t\r", c);
    if (d == std::string_view::npos) d = line.size();
    out.cues.push_back({t, std::string(line.substr(c, d - c)), {file, line_no, static_cast<std::uint32_t>(c + 1)}});
  }
  if (!ok) return std::nullopt;
  if (out.cues.empty()) {
    sink.error({file, 1, 1}, "no cues in the file");
    return std::nullopt;
  }
  return out;
}

std::optional<Transcription> transcriptionFromCues(const CueFile& cues, DiagnosticSink& sink) {
  Transcription t;
  t.method = "cues";
  bool ok = true;
  for (std::size_t i = 0; i < cues.cues.size(); ++i) {
    const Cue& c = cues.cues[i];
    std::string phone;
    if (c.label.size() == 1) {
      if (auto p = positionFromRhubarb(static_cast<char>(std::toupper(static_cast<unsigned char>(c.label[0])))))
        phone = std::string(representativePhone(*p));
    }
    if (phone.empty()) {
      std::string u;
      for (char ch : c.label) u += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
      while (u.size() > 1 && std::isdigit(static_cast<unsigned char>(u.back()))) u.pop_back();
      if (u == "SP" || u == "REST" || u == "<SIL>" || u == "SILENCE") u = "SIL";
      if (isPhone(u)) phone = u;
      else if (auto p = positionFromName(c.label)) phone = std::string(representativePhone(*p));
    }
    if (phone.empty()) {
      sink.error(c.loc, "unknown cue '" + c.label + "': expected a Rhubarb shape (A-H, X), an ARPAbet phoneme or SIL");
      ok = false;
      continue;
    }
    if (i > 0 && c.time < cues.cues[i - 1].time) {
      sink.error(c.loc, "the cue times go back (" + formatDouble(c.time) + " s after " + formatDouble(cues.cues[i - 1].time) + " s)");
      ok = false;
      continue;
    }
    t.phones.push_back({phone, c.time, c.time, -1});
  }
  if (!ok) return std::nullopt;
  for (std::size_t i = 0; i + 1 < t.phones.size(); ++i) t.phones[i].end = t.phones[i + 1].start;
  // The last cue: JSON gives its end; a TSV ends with a rest cue at the end (Rhubarb's form);
  // anything else lasts a tenth of a second, with a warning. Unit: seconds.
  Phone& last = t.phones.back();
  if (cues.end && *cues.end >= last.start) {
    last.end = *cues.end;
  } else if (last.phone == "SIL") {
    last.end = last.start;
  } else {
    last.end = last.start + 0.1;
    sink.warning(cues.cues.back().loc, "the last cue is not a rest: it is taken to last 0.1 s");
  }
  t.duration = last.end;
  std::erase_if(t.phones, [](const Phone& p) { return p.end <= p.start; });
  if (t.phones.empty() || t.phones.front().start > 0) t.phones.insert(t.phones.begin(), {"SIL", 0, t.phones.empty() ? 0 : t.phones.front().start, -1});
  std::erase_if(t.phones, [](const Phone& p) { return p.end <= p.start; });
  return t;
}

}  // namespace iface::speech
