# Readers of the animator's text formats: actions (paper 4.1), expression sets, scene scripts and
# live commands (paper 5). Buffers in, descriptions and diagnostics out; load.cpp adds file reading.
iface_add_library(iface_anim_parsers
  SOURCES lexer.cpp action_parser.cpp expression_parser.cpp script_parser.cpp load.cpp live.cpp
  DEPS iface_anim)
