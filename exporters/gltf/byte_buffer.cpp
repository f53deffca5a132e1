#include "exporters/gltf/byte_buffer.h"

#include <cstdlib>
#include <new>

namespace iface::gltf_detail {

void ByteBuffer::grow(std::size_t n) {
  void* q = std::realloc(p_, n);
  if (!q) throw std::bad_alloc();
  p_ = static_cast<unsigned char*>(q);
  cap_ = n;
}

void ByteBuffer::release() noexcept {
  std::free(p_);
  p_ = nullptr;
}

}  // namespace iface::gltf_detail
