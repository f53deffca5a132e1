# The animator (Wey & Zuffo 2000, section 4): curves, envelopes, actions, groups, composition and
# the runtime. Time in, weights over the BLE out; no geometry.
iface_add_library(iface_anim
  SOURCES action.cpp compositor.cpp curve.cpp expressions.cpp noise.cpp runtime.cpp script.cpp suggest.cpp
          timeline.cpp
  DEPS iface_base)
