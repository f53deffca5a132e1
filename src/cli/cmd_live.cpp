// iface live: the face driven in real time by commands on stdin (paper section 5: "any program
// that uses CG humans as its user interface ... can use InterFace to render the facial
// expressions"). One JSON line per frame on stdout.
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <mutex>
#include <thread>

#include "cli/anim_common.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "iface/anim/timeline.h"
#include "parsers/anim/live.h"

namespace iface::cli {

namespace {

// Lines read from stdin on their own thread, handed to the ticking thread (the runtime is not
// thread-safe).
struct LineQueue {
  std::mutex mutex;
  std::deque<std::string> lines;
  bool eof = false;
};

}  // namespace

int runLive(int argc, char** argv) {
  std::vector<OptionSpec> opts = animationOptions(false);
  opts.push_back({"--script", "", true, false, "FILE", "a scene script played from the start (groups, idle actions)"});
  opts.push_back({"--duration", "", true, false, "S", "stop after S seconds (default: when stdin ends and nothing plays)"});
  opts.push_back({"--simulate", "", false, false, "",
                  "do not wait for the clock: read all of stdin first, then print the frames at once"});
  Args args("live", "RIG --actions FILE... [--expressions FILE...] [--script FILE] [--fps N] [--duration S]",
            "Reads commands from stdin, one per line, in the scene-script syntax ('at T' counts from the\n"
            "start, 'at now' / 'at +T' / no 'at' from the moment the line arrives), and writes one JSON\n"
            "line per frame: first {\"names\": [...]}, then {\"time\": T, \"weights\": [...]} in rig order.\n"
            "A program that renders the face can drive it through a pipe. Errors in a line go to stderr\n"
            "as <stdin>:LINE:COL: error: ... and the stream goes on. See docs/animation.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  AnimationInputs in;
  bool usage = false;
  if (!loadAnimationInputs(args, false, in, &usage)) return usage ? kExitUsage : kExitError;
  anim::RuntimeOptions ro;
  ro.seed = in.seed;
  anim::Runtime rt(in.animation->library, ro);
  if (in.animation->script) rt.load(*in.animation->script);
  anim::LiveInput input(rt, "<stdin>", anim::resolverIncludeReader(in.resolver));
  const double dt = 1.0 / in.fps;
  std::string line_out;
  anim::appendNamesJson(line_out, in.rig->expressionNames());
  std::printf("%s\n", line_out.c_str());
  std::fflush(stdout);
  auto feed = [&](const std::string& l) {
    DiagnosticSink sink;
    input.line(l, sink);
    printDiagnostics(sink);
  };
  auto frame = [&](double t) {
    rt.advanceTo(t);
    line_out.clear();
    anim::appendFrameJson(line_out, t, rt.weights());
    line_out += '\n';
    std::fwrite(line_out.data(), 1, line_out.size(), stdout);
  };
  auto idle = [&]() { return rt.activeInstances() == 0 && rt.pendingCommands() == 0; };
  if (args.has("--simulate")) {
    std::string l;
    while (std::getline(std::cin, l)) feed(l);
    for (std::size_t i = 0;; ++i) {
      double t = static_cast<double>(i) * dt;
      if (in.duration ? t > *in.duration + 1e-9 : (i > 0 && idle())) break;
      frame(t);
    }
    std::fflush(stdout);
    return kExitOk;
  }
  LineQueue q;
  std::thread reader([&q] {
    std::string l;
    while (std::getline(std::cin, l)) {
      std::lock_guard<std::mutex> lock(q.mutex);
      q.lines.push_back(std::move(l));
    }
    std::lock_guard<std::mutex> lock(q.mutex);
    q.eof = true;
  });
  reader.detach();  // stdin may never close; the process ends without joining it
  auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0;; ++i) {
    double t = static_cast<double>(i) * dt;
    std::this_thread::sleep_until(start + std::chrono::duration<double>(t));
    bool eof;
    std::deque<std::string> lines;
    {
      std::lock_guard<std::mutex> lock(q.mutex);
      lines.swap(q.lines);
      eof = q.eof;
    }
    for (const std::string& l : lines) feed(l);
    if (in.duration && t > *in.duration + 1e-9) break;
    frame(t);
    std::fflush(stdout);
    if (!in.duration && eof && lines.empty() && idle()) break;
  }
  return kExitOk;
}

}  // namespace iface::cli
