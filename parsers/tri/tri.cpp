#include "parsers/tri/tri.h"

#include <cmath>
#include <cstring>

namespace iface {

namespace {

// Largest coordinate accepted (heads are measured in millimetres or metres; this leaves room for
// any real model while sums of a few of them stay finite in float). Unit: model units.
constexpr float kMaxCoordinate = 1e15f;

class Reader {
 public:
  Reader(std::string_view d, FileId f, DiagnosticSink& s) : d_(d), file_(f), sink_(s) {}

  bool fail(const std::string& msg) {
    if (!failed_) sink_.error({file_, 0, 0}, "byte " + std::to_string(pos_) + ": " + msg);
    failed_ = true;
    return false;
  }
  template <class T>
  bool get(T& v, const char* what) {
    if (d_.size() - pos_ < sizeof(T)) return fail(std::string("the file ends inside ") + what);
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  // A count that must fit in the rest of the file at `bytes_each` bytes per item.
  bool count(std::int32_t& n, std::size_t bytes_each, const char* what) {
    if (!get(n, what)) return false;
    if (n < 0) return fail(std::string(what) + " is negative (" + std::to_string(n) + ")");
    if (bytes_each && static_cast<std::uint64_t>(n) * bytes_each > d_.size()) return fail(std::string(what) + " (" +
                                                                                           std::to_string(n) +
                                                                                           ") is more than the file holds");
    return true;
  }
  bool floats(std::vector<Vec3>& out, std::size_t n, const char* what) {
    if ((d_.size() - pos_) / 12 < n) return fail(std::string("the file ends inside ") + what);
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      float f[3];
      std::memcpy(f, d_.data() + pos_, 12);
      // Coordinates must be finite and within kMaxCoordinate: NaN, infinities and values whose
      // sums overflow would otherwise travel into every file written.
      for (float x : f)
        if (!(std::fabs(x) <= kMaxCoordinate))
          return fail(std::string(what) + ": item " + std::to_string(i) + " is not a finite number within +-1e15");
      pos_ += 12;
      out[i] = Vec3(f[0], f[1], f[2]);
    }
    return true;
  }
  template <std::size_t N>
  bool ints(std::vector<std::array<std::int32_t, N>>& out, std::size_t n, const char* what) {
    if ((d_.size() - pos_) / (4 * N) < n) return fail(std::string("the file ends inside ") + what);
    out.resize(n);
    if (n) std::memcpy(out.data(), d_.data() + pos_, n * 4 * N);  // an empty vector's data() may be null
    pos_ += n * 4 * N;
    return true;
  }
  bool text(std::string& s, const char* what) {
    std::int32_t n = 0;
    if (!count(n, 1, what)) return false;
    if (d_.size() - pos_ < static_cast<std::size_t>(n)) return fail(std::string("the file ends inside ") + what);
    s.assign(d_.data() + pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    std::size_t nul = s.find('\0');
    if (nul != std::string::npos) s.resize(nul);
    return true;
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return d_.size() - pos_; }
  void skip(std::size_t n) { pos_ += n; }

 private:
  std::string_view d_;
  std::size_t pos_ = 0;
  FileId file_;
  DiagnosticSink& sink_;
  bool failed_ = false;
};

}  // namespace

std::unique_ptr<TriHead> parseTri(std::string_view bytes, const std::string& name, DiagnosticSink& sink) {
  Reader r(bytes, internFileName(name), sink);
  if (bytes.size() < 8 || bytes.substr(0, 8) != "FRTRI003") {
    r.fail(bytes.substr(0, 5) == "FRTRI" ? "only the FRTRI003 version of the TRI format is supported"
                                         : "not a FaceGen TRI file (expected the magic 'FRTRI003')");
    return nullptr;
  }
  r.skip(8);
  std::int32_t V, T, Q, LV, LS, X, ext, Md, Ms, K;
  if (!r.count(V, 12, "the vertex count") || !r.count(T, 12, "the triangle count") || !r.count(Q, 16, "the quad count") ||
      !r.count(LV, 8, "the labelled vertex count") || !r.count(LS, 24, "the labelled surface point count") ||
      !r.count(X, 8, "the texture coordinate count") || !r.get(ext, "the header") ||
      !r.count(Md, 12, "the difference morph count") || !r.count(Ms, 8, "the stat morph count") ||
      !r.count(K, 12, "the stat morph vertex count"))
    return nullptr;
  if (r.left() < 16) {
    r.fail("the file ends inside the header");
    return nullptr;
  }
  r.skip(16);  // reserved
  auto head = std::make_unique<TriHead>();
  std::vector<Vec3> stat_positions;
  if (!r.floats(head->vertices, static_cast<std::size_t>(V), "the vertices") ||
      !r.floats(stat_positions, static_cast<std::size_t>(K), "the stat morph positions") ||
      !r.ints(head->triangles, static_cast<std::size_t>(T), "the triangles") ||
      !r.ints(head->quads, static_cast<std::size_t>(Q), "the quads"))
    return nullptr;
  for (const auto& t : head->triangles)
    for (std::int32_t v : t)
      if (v < 0 || v >= V) return r.fail("a triangle uses vertex " + std::to_string(v) + " of " + std::to_string(V)), nullptr;
  for (const auto& q : head->quads)
    for (std::int32_t v : q)
      if (v < 0 || v >= V) return r.fail("a quad uses vertex " + std::to_string(v) + " of " + std::to_string(V)), nullptr;
  for (std::int32_t i = 0; i < LV; ++i) {
    std::int32_t v;
    std::string label;
    if (!r.get(v, "a labelled vertex") || !r.text(label, "a vertex label")) return nullptr;
    head->labelled_vertices.emplace_back(v, label);
  }
  for (std::int32_t i = 0; i < LS; ++i) {
    std::int32_t tri;
    float bary[3];
    std::string label;
    if (!r.get(tri, "a labelled surface point") || !r.get(bary, "a labelled surface point") ||
        !r.text(label, "a surface point label"))
      return nullptr;
  }
  if (ext & 1) {
    std::vector<Vec3> unused;
    if (static_cast<std::size_t>(X) > r.left() / 8) return r.fail("the file ends inside the texture coordinates"), nullptr;
    head->uvs.resize(static_cast<std::size_t>(X));
    for (auto& uv : head->uvs) {
      if (!r.get(uv[0], "the texture coordinates") || !r.get(uv[1], "the texture coordinates")) return nullptr;
      if (!std::isfinite(uv[0]) || !std::isfinite(uv[1]))
        return r.fail("a texture coordinate is not a finite number"), nullptr;
    }
    if (!r.ints(head->triangle_uvs, static_cast<std::size_t>(T), "the triangle texture indices") ||
        !r.ints(head->quad_uvs, static_cast<std::size_t>(Q), "the quad texture indices"))
      return nullptr;
    for (const auto& t : head->triangle_uvs)
      for (std::int32_t v : t)
        if (v < 0 || v >= X) return r.fail("a texture index is out of range"), nullptr;
    for (const auto& q : head->quad_uvs)
      for (std::int32_t v : q)
        if (v < 0 || v >= X) return r.fail("a texture index is out of range"), nullptr;
  }
  // Difference morphs: offset = delta * scale, for every vertex (the moved ones are kept).
  for (std::int32_t m = 0; m < Md; ++m) {
    TriMorph morph;
    float scale = 0;
    if (!r.text(morph.name, "a morph name") || !r.get(scale, "a morph scale")) return nullptr;
    // An int16 delta times the scale must stay a coordinate: |scale| * 32768 <= kMaxCoordinate.
    if (!(std::fabs(scale) <= kMaxCoordinate / 32768.0f))
      return r.fail("the scale of morph '" + morph.name + "' is not a finite number within +-3e10"), nullptr;
    if (r.left() / 6 < static_cast<std::size_t>(V)) return r.fail("the file ends inside morph '" + morph.name + "'"), nullptr;
    for (std::int32_t v = 0; v < V; ++v) {
      std::int16_t d[3];
      r.get(d, "a morph delta");
      if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
      morph.indices.push_back(static_cast<std::uint32_t>(v));
      morph.positions.push_back(head->vertices[static_cast<std::size_t>(v)] + Vec3(d[0], d[1], d[2]) * scale);
    }
    head->morphs.push_back(std::move(morph));
  }
  head->difference_morphs = head->morphs.size();
  // Stat morphs: k vertex indices; their targets are the next k entries of the stat block.
  std::size_t next_stat = 0;
  for (std::int32_t m = 0; m < Ms; ++m) {
    TriMorph morph;
    morph.stat = true;
    std::int32_t k = 0;
    if (!r.text(morph.name, "a morph name") || !r.count(k, 4, "a stat morph's vertex count")) return nullptr;
    if (next_stat + static_cast<std::size_t>(k) > stat_positions.size())
      return r.fail("stat morph '" + morph.name + "' needs more targets than the stat block holds"), nullptr;
    for (std::int32_t i = 0; i < k; ++i) {
      std::int32_t v;
      if (!r.get(v, "a stat morph index")) return nullptr;
      if (v < 0 || v >= V) return r.fail("stat morph '" + morph.name + "' moves vertex " + std::to_string(v)), nullptr;
      morph.indices.push_back(static_cast<std::uint32_t>(v));
      morph.positions.push_back(stat_positions[next_stat++]);
    }
    head->morphs.push_back(std::move(morph));
  }
  if (r.left() != 0) {
    sink.warning({internFileName(name), 0, 0}, "byte " + std::to_string(r.pos()) + ": " + std::to_string(r.left()) +
                                                    " bytes after the last morph are ignored");
  }
  return head;
}

}  // namespace iface
