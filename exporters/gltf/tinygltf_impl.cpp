// The one translation unit that compiles tinygltf (and the stb image codecs it uses). It is built
// with hidden symbol visibility in its own target (iface_tinygltf): Debian's libdraco.so exports an
// older copy of tinygltf and stb_image, and ours must neither interpose nor be interposed by it.
// See docs/building.md.
#define TINYGLTF_IMPLEMENTATION
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define TINYGLTF_USE_CPP14
#include <tiny_gltf.h>
