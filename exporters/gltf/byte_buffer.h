// Internal to exporters/gltf: the glTF binary buffer under construction.
#pragma once

#include <cstddef>
#include <cstring>

namespace iface::gltf_detail {

// A growable byte buffer. Why not std::vector: the glTF buffer of a large scene grows to tens of
// megabytes by appending, and a vector that grows copies everything into a new block each time
// (whose fresh pages the system must also zero). This one grows with realloc, which extends the
// block where it lies when the memory after it is free, as it mostly is for the last large block
// made; on the corpus's largest file a --meshopt conversion took 10 % less CPU time (docs/gltf.md,
// "Speed"). A mapping of its own grown by mremap was tried and was slower: fresh pages cost more
// than reused ones.
class ByteBuffer {
 public:
  ByteBuffer() = default;
  ByteBuffer(const ByteBuffer&) = delete;
  ByteBuffer& operator=(const ByteBuffer&) = delete;
  ByteBuffer(ByteBuffer&& o) noexcept { take(o); }
  ByteBuffer& operator=(ByteBuffer&& o) noexcept {
    if (this != &o) {
      release();
      take(o);
    }
    return *this;
  }
  ~ByteBuffer() { release(); }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return cap_; }
  bool empty() const { return size_ == 0; }
  unsigned char* data() { return p_; }
  const unsigned char* data() const { return p_; }
  unsigned char* begin() { return p_; }
  unsigned char* end() { return p_ + size_; }
  const unsigned char* begin() const { return p_; }
  const unsigned char* end() const { return p_ + size_; }
  unsigned char& operator[](std::size_t i) { return p_[i]; }
  unsigned char operator[](std::size_t i) const { return p_[i]; }

  // Room for `n` bytes in all (throws std::bad_alloc when there is none).
  void reserve(std::size_t n) {
    if (n > cap_) grow(n);
  }
  // New bytes are zero.
  void resize(std::size_t n) {
    if (n > size_) {
      if (n > cap_) grow(n > 2 * cap_ ? n : 2 * cap_);
      std::memset(p_ + size_, 0, n - size_);
    }
    size_ = n;
  }
  // New bytes left as they are, for the caller to write every one of them: zeroing first touched
  // each fresh page twice (a twentieth of a --meshopt conversion of 4,000 shapes).
  void resizeForOverwrite(std::size_t n) {
    if (n > cap_) grow(n > 2 * cap_ ? n : 2 * cap_);
    size_ = n;
  }
  void append(const void* bytes, std::size_t n) {
    if (n == 0) return;
    if (size_ + n > cap_) grow(size_ + n > 2 * cap_ ? size_ + n : 2 * cap_);
    std::memcpy(p_ + size_, bytes, n);
    size_ += n;
  }
  void push_back(unsigned char c) { append(&c, 1); }
  void clear() { size_ = 0; }

 private:
  void grow(std::size_t n);
  void release() noexcept;
  void take(ByteBuffer& o) noexcept {
    p_ = o.p_;
    size_ = o.size_;
    cap_ = o.cap_;
    o.p_ = nullptr;
    o.size_ = o.cap_ = 0;
  }

  unsigned char* p_ = nullptr;
  std::size_t size_ = 0;
  std::size_t cap_ = 0;
};

}  // namespace iface::gltf_detail
