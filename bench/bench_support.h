// Shared pieces of the benchmarks: the generated test mesh, heap accounting, timing.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace iface::bench {

// A VRML97 file with one IndexedFaceSet: a wavy grid of `vertices` points (rounded up to a full
// grid) and quads between them, numbers printed as a modeller would (5 decimals). 200,000
// vertices make about 11 MB. Deterministic.
std::string makeBigIndexedFaceSet(std::size_t vertices);

// Heap accounting (the bench binaries replace global operator new/delete): bytes live now and
// the peak since the last resetPeak().
std::size_t heapLive();
std::size_t heapPeak();
void resetHeapPeak();

// Peak resident set size of the process so far. Unit: bytes.
std::size_t maxRss();

double nowSeconds();

// The best (minimum) wall time of `runs` calls of f. Unit: seconds.
template <class F>
double bestOf(int runs, F&& f) {
  double best = 1e300;
  for (int i = 0; i < runs; ++i) {
    double t0 = nowSeconds();
    f();
    double t = nowSeconds() - t0;
    if (t < best) best = t;
  }
  return best;
}

}  // namespace iface::bench
