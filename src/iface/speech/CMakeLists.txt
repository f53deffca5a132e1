# Speech as an input (docs/lipsync.md): audio through libsndfile (LGPL, linked dynamically) and
# libsamplerate (BSD), phoneme recognition and alignment through PocketSphinx (BSD), Preston Blair
# positions with coarticulation, cue files. espeak-ng (GPL) is never linked: the tests and the demo
# run it as a separate program.
iface_add_library(iface_speech
  SOURCES audio.cpp phonemes.cpp recognize.cpp lipsync.cpp
  DEPS iface_base
  PRIVATE_DEPS iface_pocketsphinx PkgConfig::SNDFILE PkgConfig::SAMPLERATE nlohmann_json::nlohmann_json Threads::Threads)
