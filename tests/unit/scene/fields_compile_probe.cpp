// Compiled (not linked) by ctest: with IFACE_PROBE_misspelt it names a field IndexedFaceSet does
// not have and must fail to compile; with IFACE_PROBE_right it must compile.
#include "iface/scene/node_fields.h"

namespace iface {
#ifdef IFACE_PROBE_misspelt
constexpr FieldKey kProbe = fields::IndexedFaceSet::coordIndx;
#else
constexpr FieldKey kProbe = fields::IndexedFaceSet::coordIndex;
#endif
static_assert(kProbe.type == FieldType::MFInt32);
}  // namespace iface
