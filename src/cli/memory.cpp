// Memory of the `iface` command on transparent huge pages, reused instead of returned.
//
// Why: converting a big scene touches tens of megabytes of fresh memory, and on virtual machines
// each 4 KiB page fault costs microseconds. Measured on the corpus's largest file (7.7 MB, 863
// shapes; bench/corpus_convert_bench.sh): with glibc's defaults a conversion took 12,700 page
// faults and 185 ms of CPU; with only its large blocks on huge pages, 5,450 faults and 115 ms;
// with the whole heap on huge pages and freed blocks kept for reuse, about 700 faults and 66-76 ms.
//
// How, with glibc's own allocator:
// - Blocks up to kHeapLimit come from the heap (M_MMAP_THRESHOLD): a block freed there is reused
//   by the next allocation instead of being unmapped and faulted in again, as a growing vector's
//   old storage is; the heap's top is returned to the system only past kTrimThreshold.
// - The heap is marked MADV_HUGEPAGE as it grows (glibc's tunable glibc.malloc.hugetlb=1 does the
//   same, but only from the environment): operator new looks at the break after each malloc,
//   which costs a load (sbrk(0) reads a variable), and advises what is new. The heap grows in
//   steps of at least kTopPad so that whole 2 MiB pages fit in each step.
// - Blocks beyond kHeapLimit are mapped 2 MiB-aligned and marked MADV_HUGEPAGE, and unmapped when
//   freed (a mesh that big is rarely freed and made again).
// - Once a block beyond kHeapLimit is asked for, the scene is a large one and peak memory matters
//   more than reuse: blocks from kLeanLimit on are mapped (and returned when freed) from then on.
//   Without this, a 128 MB grid rendered in a peak of 541 MB instead of the 494 MB it took with
//   every block of 1 MiB and more mapped (bench/render_bench.sh).
// Every operator-new block carries a 16-byte header saying where it came from. Not used in
// sanitizer builds, whose allocators must see every block.
#include <cstddef>  // defines __GLIBC__ on glibc systems, tested below

#if !defined(__SANITIZE_ADDRESS__) && !defined(IFACE_NO_HUGE_ALLOC)
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IFACE_NO_HUGE_ALLOC 1
#endif
#endif
#endif

#if !defined(__SANITIZE_ADDRESS__) && !defined(IFACE_NO_HUGE_ALLOC) && defined(__linux__) && defined(__GLIBC__)

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHeader = 16;                   // keeps the 16-byte alignment of operator new
constexpr std::size_t kHugePage = 2u << 20;           // Unit: bytes (2 MiB, the x86-64 THP size)
constexpr std::size_t kHeapLimit = 32u << 20;         // Unit: bytes; glibc's largest M_MMAP_THRESHOLD
constexpr std::size_t kTrimThreshold = 256u << 20;    // Unit: bytes of free heap top kept
constexpr std::size_t kTopPad = 16u << 20;            // Unit: bytes the heap grows by at least
constexpr std::size_t kLeanLimit = 1u << 20;          // Unit: bytes; mapped from here on once lean
constexpr std::size_t kFirstHeap = 30u << 20;         // Unit: bytes of heap made at start (virtual)

struct Header {
  std::size_t mapped;  // 0: from malloc; else the bytes mapped at `base`
  void* base;
};
static_assert(sizeof(Header) == kHeader);

std::atomic<std::uintptr_t> g_advised{0};      // the heap is advised up to this address
std::atomic<std::size_t> g_limit{kHeapLimit};  // larger blocks are mapped by operator new

// Marks the part of the heap grown since the last call MADV_HUGEPAGE. The heap is one mapping
// that grows at its end; the kernel joins the advised pieces into one region again.
void adviseHeap() {
  const auto top = reinterpret_cast<std::uintptr_t>(sbrk(0));
  std::uintptr_t from = g_advised.load(std::memory_order_relaxed);
  if (top <= from) return;
  // Threads that race here advise a range twice, which is harmless.
  g_advised.store(top, std::memory_order_relaxed);
  if (from == 0) from = top - 1;
  from &= ~static_cast<std::uintptr_t>(getpagesize() - 1);
  madvise(reinterpret_cast<void*>(from), top - from, MADV_HUGEPAGE);
}

// A block beyond kHeapLimit means a large scene (the text of a file that size, or its mesh): from
// then on blocks of kLeanLimit and more are mapped too, and returned when freed, as peak memory
// matters more than their reuse.
void becomeLean() {
  if (g_limit.load(std::memory_order_relaxed) <= kLeanLimit) return;
  g_limit.store(kLeanLimit, std::memory_order_relaxed);
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kLeanLimit));
}

// Runs before main: the settings above, and the heap grown once by kFirstHeap, advised, and left
// free. The advice must come before the pages are touched: a 2 MiB range with one small page in
// it stays in small pages, and malloc writes a header just past each block it carves from a grown
// heap, before operator new can advise the growth. So the heap is grown here, untouched, and later
// growth comes in steps of kTopPad, of which only the 2 MiB that holds that header is lost.
struct HeapSettings {
  HeapSettings() {
    mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapLimit));
    mallopt(M_TRIM_THRESHOLD, static_cast<int>(kTrimThreshold));
    mallopt(M_TOP_PAD, static_cast<int>(kTopPad));
    const auto begin = reinterpret_cast<std::uintptr_t>(sbrk(0));
    if (void* p = std::malloc(kFirstHeap)) {
      g_advised.store(begin, std::memory_order_relaxed);
      adviseHeap();
      std::free(p);
    }
  }
};
const HeapSettings g_heap_settings;

void* allocate(std::size_t n) {
  if (n > g_limit.load(std::memory_order_relaxed) - kHeader) {
    if (n > kHeapLimit - kHeader) becomeLean();
    std::size_t size = (n + kHeader + kHugePage - 1) / kHugePage * kHugePage;
    std::size_t span = size + kHugePage;  // room to align the start to a huge page
    void* raw = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw != MAP_FAILED) {
      auto start = (reinterpret_cast<std::uintptr_t>(raw) + kHugePage - 1) / kHugePage * kHugePage;
      auto* base = reinterpret_cast<char*>(start);
      madvise(base, size, MADV_HUGEPAGE);
      auto* h = reinterpret_cast<Header*>(base);
      h->mapped = span;
      h->base = raw;
      return base + kHeader;
    }
  }
  void* p = std::malloc(n + kHeader);
  if (!p) return nullptr;
  adviseHeap();
  auto* h = static_cast<Header*>(p);
  h->mapped = 0;
  h->base = p;
  return static_cast<char*>(p) + kHeader;
}

void release(void* p) noexcept {
  if (!p) return;
  auto* h = reinterpret_cast<Header*>(static_cast<char*>(p) - kHeader);
  if (h->mapped) munmap(h->base, h->mapped);
  else std::free(h->base);
}

void* allocateOrThrow(std::size_t n) {
  for (;;) {
    if (void* p = allocate(n)) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

}  // namespace

void* operator new(std::size_t n) { return allocateOrThrow(n); }
void* operator new[](std::size_t n) { return allocateOrThrow(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocate(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocate(n); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }

#endif
