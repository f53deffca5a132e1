# Speech as an input (docs/lipsync.md): audio through libsndfile (LGPL, loaded at first use) and
# libsamplerate (BSD), phoneme recognition and alignment through PocketSphinx (BSD, loaded at
# first use: dynlib.h; only their headers are needed to build), Preston Blair
# positions with coarticulation, cue files. espeak-ng (GPL) is never linked: the tests and the demo
# run it as a separate program.
iface_add_library(iface_speech
  SOURCES audio.cpp dynlib.cpp phonemes.cpp recognize.cpp lipsync.cpp
  DEPS iface_base
  PRIVATE_DEPS iface_pocketsphinx_headers iface_sndfile_headers ${CMAKE_DL_LIBS} PkgConfig::SAMPLERATE nlohmann_json::nlohmann_json Threads::Threads)
