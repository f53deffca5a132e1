#include "iface/speech/dynlib.h"

#include <dlfcn.h>

namespace iface::speech::detail {

DynamicLibrary::DynamicLibrary(const char* soname, const char* package) : soname_(soname) {
  // RTLD_LOCAL: the library's symbols serve only the lookups made here.
  handle_ = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
  if (!handle_) {
    const char* why = dlerror();
    error_ = std::string("cannot load ") + soname + " (Debian package " + package + "): " + (why ? why : "not found");
  }
}

void* DynamicLibrary::symbol(const char* name) {
  if (!handle_) return nullptr;
  void* p = dlsym(handle_, name);
  if (!p && error_.empty()) error_ = soname_ + " has no function " + name;
  return p;
}

}  // namespace iface::speech::detail
