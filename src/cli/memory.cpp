// Large allocations of the `iface` command on transparent huge pages. Converting a big mesh
// touches tens of megabytes of fresh memory, and on virtual machines each 4 KiB page fault costs
// microseconds: an 11 MB VRML file spent half its conversion time faulting pages in. Blocks of
// 1 MiB and more are mapped 2 MiB-aligned and marked MADV_HUGEPAGE (512 times fewer faults);
// everything else goes to malloc. Every block carries a 16-byte header saying which it is.
// Not used in sanitizer builds, whose allocators must see every block.
#if !defined(__SANITIZE_ADDRESS__) && !defined(IFACE_NO_HUGE_ALLOC)
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define IFACE_NO_HUGE_ALLOC 1
#endif
#endif
#endif

#if !defined(__SANITIZE_ADDRESS__) && !defined(IFACE_NO_HUGE_ALLOC) && defined(__linux__)

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHeader = 16;                  // keeps the 16-byte alignment of operator new
constexpr std::size_t kHugeThreshold = 1u << 20;     // Unit: bytes (1 MiB)
constexpr std::size_t kHugePage = 2u << 20;          // Unit: bytes (2 MiB, x86-64 THP size)

struct Header {
  std::size_t mapped;  // 0: from malloc; else the bytes mapped at `base`
  void* base;
};
static_assert(sizeof(Header) == kHeader);

void* allocate(std::size_t n) {
  if (n >= kHugeThreshold) {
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
