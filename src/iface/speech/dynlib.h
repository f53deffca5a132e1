// Internal to src/iface/speech: a shared library loaded at first use.
//
// Why: PocketSphinx (with sphinxbase, BLAS, LAPACK and the Fortran runtime) and libsndfile (with
// its FLAC, Ogg, Vorbis, Opus and MPEG codecs) are fourteen shared libraries, and loading them
// cost about 2.5 ms of CPU at every start of the `iface` command (measured: a program linking
// them starts in 6.8 ms, one without them in 4.6 ms), a tenth of converting a small file, for
// the few verbs that use speech or write sound. They are loaded when first used instead.
#pragma once

#include <string>

namespace iface::speech::detail {

class DynamicLibrary {
 public:
  // `soname`: the file to load (the dynamic linker's search); `package`: the Debian package that
  // installs it, for the message when it is missing.
  DynamicLibrary(const char* soname, const char* package);
  DynamicLibrary(const DynamicLibrary&) = delete;
  DynamicLibrary& operator=(const DynamicLibrary&) = delete;

  // Sets `fn` to the function `name` of the library or of a library it depends on (nullptr, and
  // error() says which, when it is not there).
  template <class Fn>
  void find(Fn*& fn, const char* name) {
    fn = reinterpret_cast<Fn*>(symbol(name));
  }
  // Empty when the library and every function looked up so far were found.
  const std::string& error() const { return error_; }

 private:
  void* symbol(const char* name);
  void* handle_ = nullptr;
  std::string soname_;
  std::string error_;
};

}  // namespace iface::speech::detail

// Declares `struct NAME` holding, for each function f that FUNCTIONS(X) lists as X(f), a member
// `f` of f's own pointer type, looked up in the library `soname` (Debian package `package`) when
// the struct is made; `lib.error()` says what was not found. The functions' declarations come from
// the library's headers.
#define IFACE_DYNAMIC_API_MEMBER(f) decltype(&::f) f = nullptr;
#define IFACE_DYNAMIC_API_LOOKUP(f) lib.find(f, #f);
#define IFACE_DYNAMIC_API(NAME, soname, package, FUNCTIONS) \
  struct NAME {                                             \
    FUNCTIONS(IFACE_DYNAMIC_API_MEMBER)                     \
    ::iface::speech::detail::DynamicLibrary lib{soname, package}; \
    NAME() { FUNCTIONS(IFACE_DYNAMIC_API_LOOKUP) }          \
  }
