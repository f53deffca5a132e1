// Test helpers for the VRML97 reader.
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "iface/base/diagnostics.h"
#include "parsers/vrml97/parser.h"

namespace iface::test {

struct Parsed {
  std::unique_ptr<Scene> scene;
  DiagnosticSink sink;
  // "LINE:COL: error: message" for each diagnostic (file name left out).
  std::vector<std::string> lines() const {
    std::vector<std::string> out;
    for (const Diagnostic& d : sink.diagnostics()) {
      std::string s = std::to_string(d.loc.line) + ":" + std::to_string(d.loc.col) + ": ";
      s += d.severity == Severity::kError ? "error: " : d.severity == Severity::kWarning ? "warning: " : "note: ";
      s += d.message;
      out.push_back(s);
    }
    return out;
  }
  std::string all() const {
    std::string s;
    for (const std::string& l : lines()) s += l + "\n";
    return s;
  }
  std::vector<std::string> errors() const {
    std::vector<std::string> out;
    for (const std::string& l : lines())
      if (l.find(": error: ") != std::string::npos) out.push_back(l);
    return out;
  }
};

inline Parsed parse(const std::string& text, ParseOptions opts = {}, const std::string& name = "test.wrl") {
  Parsed p;
  p.scene = parseVrml(text, name, opts, p.sink);
  return p;
}

inline const char* kHeader = "#VRML V2.0 utf8\n";

}  // namespace iface::test
