#include "bench_support.h"

#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "iface/base/text.h"

namespace iface::bench {

namespace {
std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};

void* countedAlloc(std::size_t n) {
  // Each block carries its size in a 16-byte header (keeps 16-byte alignment).
  void* p = std::malloc(n + 16);
  if (!p) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  std::size_t live = g_live.fetch_add(n) + n;
  std::size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return static_cast<char*>(p) + 16;
}

void countedFree(void* q) {
  if (!q) return;
  char* p = static_cast<char*>(q) - 16;
  g_live.fetch_sub(*reinterpret_cast<std::size_t*>(p));
  std::free(p);
}
}  // namespace

std::size_t heapLive() { return g_live.load(); }
std::size_t heapPeak() { return g_peak.load(); }
void resetHeapPeak() { g_peak.store(g_live.load()); }

std::size_t maxRss() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<std::size_t>(ru.ru_maxrss) * 1024;  // ru_maxrss is in KiB on Linux
}

double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string makeBigIndexedFaceSet(std::size_t vertices) {
  std::size_t side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(vertices))));
  std::string s = "#VRML V2.0 utf8\n# generated: a wavy grid for parser and converter benchmarks\n"
                  "Shape {\n  appearance Appearance { material Material { diffuseColor 0.8 0.7 0.6 } }\n"
                  "  geometry IndexedFaceSet {\n    creaseAngle 1.0\n    coord Coordinate {\n      point [\n";
  char buf[96];
  for (std::size_t j = 0; j < side; ++j) {
    for (std::size_t i = 0; i < side; ++i) {
      double x = static_cast<double>(i) / static_cast<double>(side - 1) * 2.0 - 1.0;
      double y = static_cast<double>(j) / static_cast<double>(side - 1) * 2.0 - 1.0;
      double z = 0.1 * std::sin(7.0 * x) * std::cos(5.0 * y);
      std::snprintf(buf, sizeof buf, "%.5f %.5f %.5f,\n", x, y, z);
      s += buf;
    }
  }
  s += "      ]\n    }\n    coordIndex [\n";
  for (std::size_t j = 0; j + 1 < side; ++j) {
    for (std::size_t i = 0; i + 1 < side; ++i) {
      std::size_t a = j * side + i;
      std::snprintf(buf, sizeof buf, "%zu %zu %zu %zu -1\n", a, a + 1, a + side + 1, a + side);
      s += buf;
    }
  }
  s += "    ]\n  }\n}\n";
  return s;
}

}  // namespace iface::bench

// Global allocation hooks for heap accounting in the benchmark binaries.
void* operator new(std::size_t n) { return iface::bench::countedAlloc(n); }
void* operator new[](std::size_t n) { return iface::bench::countedAlloc(n); }
void operator delete(void* p) noexcept { iface::bench::countedFree(p); }
void operator delete[](void* p) noexcept { iface::bench::countedFree(p); }
void operator delete(void* p, std::size_t) noexcept { iface::bench::countedFree(p); }
void operator delete[](void* p, std::size_t) noexcept { iface::bench::countedFree(p); }
