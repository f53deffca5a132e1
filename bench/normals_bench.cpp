// Normals benchmark (issue: the bake's normals): the per-pose cost of clause 6.23 crease normals
// with the mesh topology built once and reused, against building it again for every pose (what
// the bake did: a half-edge mesh per call), and against a bare accumulation of face normals onto
// points (no creases, no adjacency: the floor). Wall and CPU time, best of 3, and their ratios.
// Meshes: Jane (FaceGen, when ../shared is present: imported with `iface import-tri`) and a
// generated 25,000-point grid.
//
// usage: normals_bench [--poses N] [--shared DIR]
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "bench_support.h"
#include "iface/geom/mesh.h"
#include "iface/geom/topology.h"
#include "iface/rig/normals.h"
#include "iface/scene/field_values.h"
#include "parsers/vrml97/parser.h"

namespace {

using namespace iface;

double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Timing {
  double wall = 1e300, cpu = 1e300;  // best of the runs, per pose. Unit: seconds.
};

template <class F>
Timing measure(int poses, F&& f) {
  Timing t;
  for (int run = 0; run < 3; ++run) {
    double w0 = bench::nowSeconds(), c0 = cpuSeconds();
    for (int p = 0; p < poses; ++p) f(p);
    t.wall = std::min(t.wall, (bench::nowSeconds() - w0) / poses);
    t.cpu = std::min(t.cpu, (cpuSeconds() - c0) / poses);
  }
  return t;
}

void runCase(const std::string& name, const Node& ifs, int poses) {
  const Node* coord = ifs.child("coord");
  if (!coord) return;
  const std::vector<Vec3> base = vec3sOf(coord->value("point"));
  std::vector<std::int32_t> corners;
  std::vector<std::uint32_t> start{0};
  for (const auto& f : splitFaces(ifs.value("coordIndex").ints())) {
    corners.insert(corners.end(), f.begin(), f.end());
    start.push_back(static_cast<std::uint32_t>(corners.size()));
  }
  // Poses: every point moved a little (a worst case for a sparse rig, the same work for normals).
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1e-3f, 1e-3f);
  std::vector<std::vector<Vec3>> pts(static_cast<std::size_t>(poses), base);
  for (auto& p : pts)
    for (Vec3& v : p) v += Vec3(u(rng), u(rng), u(rng));
  const float crease = ifs.value("creaseAngle").asFloat();
  const bool ccw = ifs.value("ccw").asBool();
  std::vector<Vec3> out;
  volatile float keep = 0;

  Timing rebuild = measure(poses, [&](int p) {
    MeshTopology t(corners, start, base.size());
    t.cornerNormals(pts[static_cast<std::size_t>(p)], crease, ccw, out);
    keep = keep + out[0].x;
  });
  MeshTopology cached(corners, start, base.size());
  Timing reuse = measure(poses, [&](int p) {
    cached.cornerNormals(pts[static_cast<std::size_t>(p)], crease, ccw, out);
    keep = keep + out[0].x;
  });
  // What the bakers call: per-vertex normals on the canonical vertex split, topology from the
  // per-thread cache (keyed by coordIndex content).
  DiagnosticSink sink;
  TriMesh tri = buildIndexedFaceSet(ifs, sink);
  Timing api = measure(poses, [&](int p) {
    std::vector<Vec3> n = posedVertexNormals(ifs, tri, pts[static_cast<std::size_t>(p)]);
    keep = keep + n[0].x;
  });
  // The floor: area vectors of the faces added onto their points, normalized (no creases).
  std::vector<Vec3> acc(base.size());
  Timing bare = measure(poses, [&](int p) {
    const auto& q = pts[static_cast<std::size_t>(p)];
    std::fill(acc.begin(), acc.end(), Vec3{});
    for (std::size_t f = 0; f + 1 < start.size(); ++f) {
      Vec3 a;
      const std::uint32_t b = start[f], n = start[f + 1] - b;
      for (std::uint32_t k = 0; k < n; ++k)
        a += cross(q[static_cast<std::size_t>(corners[b + k])], q[static_cast<std::size_t>(corners[b + (k + 1) % n])]);
      for (std::uint32_t k = 0; k < n; ++k) acc[static_cast<std::size_t>(corners[b + k])] += a;
    }
    for (Vec3& v : acc) v = normalize(v);
    keep = keep + acc[0].x;
  });
  // Building the topology alone (what each rebuild pays before any normal is computed).
  Timing build = measure(std::max(1, poses / 4), [&](int) {
    MeshTopology t(corners, start, base.size());
    keep = keep + static_cast<float>(t.faceCount());
  });

  std::printf("%-16s %zu points, %zu faces, %zu corners, creaseAngle %.2f\n", name.c_str(), base.size(), start.size() - 1,
              corners.size(), static_cast<double>(crease));
  auto row = [](const char* what, const Timing& t, const Timing& ref) {
    std::printf("  %-36s %8.3f ms wall %8.3f ms CPU   %6.2fx / %6.2fx the cached pose\n", what, t.wall * 1e3, t.cpu * 1e3,
                t.wall / ref.wall, t.cpu / ref.cpu);
  };
  row("rebuild topology every pose", rebuild, reuse);
  row("topology built once (cornerNormals)", reuse, reuse);
  row("posedVertexNormals (cached, gathered)", api, reuse);
  row("bare accumulation (no creases)", bare, reuse);
  row("topology build alone", build, reuse);
  std::printf("  verdict (CPU): caching saves %.1fx per pose; the cached pose costs %.1fx the bare accumulation\n",
              rebuild.cpu / reuse.cpu, reuse.cpu / bare.cpu);
}

}  // namespace

int main(int argc, char** argv) {
  int poses = 20;
  std::string shared = std::string(IFACE_SOURCE_DIR) + "/../shared";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: normals_bench [--poses N] [--shared DIR]\nPer-pose crease-normal cost with the topology "
                  "cached vs rebuilt, and against a bare accumulation (wall and CPU time).\n");
      return 0;
    }
    if (a == "--poses" && i + 1 < argc) poses = std::max(1, std::atoi(argv[++i]));
    else if (a == "--shared" && i + 1 < argc) shared = argv[++i];
    else {
      std::fprintf(stderr, "normals_bench: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  ParseOptions po;
  std::string tri = shared + "/faces/facegen/Jane.tri";
  if (std::filesystem::exists(tri)) {
    std::string dir = std::string(IFACE_BINARY_DIR) + "/bench-tmp/jane-normals";
    std::string cmd = std::string(IFACE_BINARY_DIR) + "/bin/iface import-tri " + tri + " -o " + dir + " 2>/dev/null";
    if (std::system(cmd.c_str()) == 0) {
      DiagnosticSink sink;
      auto scene = parseVrmlFile(dir + "/canonical.wrl", po, sink);
      int k = 0;
      if (scene)
        forEachNode(scene->root, false, [&](Node* n) {
          if (n->type->name == "IndexedFaceSet") runCase("Jane #" + std::to_string(k++), *n, poses);
        });
    }
  } else {
    std::fprintf(stderr, "normals_bench: %s absent; only the generated grid is measured\n", tri.c_str());
  }
  DiagnosticSink sink;
  auto grid = parseVrml(bench::makeBigIndexedFaceSet(25000), "grid.wrl", po, sink);
  forEachNode(grid->root, false, [&](Node* n) {
    if (n->type->name == "IndexedFaceSet") runCase("grid-25000", *n, poses);
  });
  return 0;
}
