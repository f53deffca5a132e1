// Animator benchmark (issue 4, performance): one frame of a scene with 5 groups, 20 active actions
// and 100 BLE expressions (target: under 5 us), against a baseline measured in the same run: a
// plain loop summing 20 x 100 floats, the least work a frame that touches every action's weights
// could do. The report gives both and their ratio.
//
// usage: anim_bench [Google Benchmark flags, e.g. --benchmark_min_time=2]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_support.h"
#include "iface/anim/runtime.h"
#include "iface/base/diagnostics.h"
#include "parsers/anim/load.h"

namespace {

using namespace iface;
using namespace iface::anim;

constexpr int kBle = 100;  // expressions
constexpr int kGroups = 5;
constexpr int kActions = 20;           // all playing
constexpr int kEntries = 5;            // per action
constexpr int kTerms = 10;             // BLE expressions per named expression
constexpr double kFrame = 1.0 / 60.0;  // Unit: seconds.

struct Scene {
  std::shared_ptr<const ActionLibrary> library;
  std::optional<Script> script;
};

// 20 named expressions over 10 BLE each; 20 actions of 5 entries mixing every curve kind, each
// entry driving a named expression (10 BLE) or a single BLE expression; 4 actions per group.
Scene makeScene() {
  std::vector<std::string> ble;
  for (int i = 0; i < kBle; ++i) ble.push_back("e" + std::to_string(i));
  std::string set;
  for (int x = 0; x < kActions; ++x) {
    set += "x" + std::to_string(x) + " =";
    for (int k = 0; k < kTerms; ++k)
      set += std::string(k ? " +" : "") + " 0." + std::to_string(1 + (x + k) % 9) + "*e" +
             std::to_string((x * 7 + k * 11) % kBle);
    set += "\n";
  }
  const char* curves[kEntries] = {"sine 0.5 0.3 0 0.2", "noise 0.7 0.5", "spline 0 0 1 1 2 -0.5 3 0.3 4 0",
                                  "impulse 3 1 0.3", "constant 0.4"};
  std::string acts;
  for (int a = 0; a < kActions; ++a) {
    acts += "Action A" + std::to_string(a) + " 0.5 inf 0.5\n";
    for (int e = 0; e < kEntries; ++e) {
      std::string expr =
          e % 2 == 0 ? "x" + std::to_string((a + e) % kActions) : "e" + std::to_string((a * 13 + e) % kBle);
      acts += expr + " 0 0.2 inf 0 " + curves[e] + "\n";
    }
  }
  std::string script;
  const char* alphas[kGroups] = {"0", "0.2", "0", "0.5", "0.1"};
  for (int g = 0; g < kGroups; ++g) script += "group g" + std::to_string(g) + " alpha " + alphas[g] + "\n";
  for (int a = 0; a < kActions; ++a)
    script += "at 0 start A" + std::to_string(a) + " in g" + std::to_string(a % kGroups) + "\n";

  DiagnosticSink sink;
  ExpressionTable table(ble);
  loadExpressions(set, "bench.set", table, sink);
  auto lib = std::make_shared<ActionLibrary>(table);
  loadActions(acts, "bench.act", table, *lib, sink);
  Scene s;
  s.script = loadScript(script, "bench.script", *lib, sink);
  s.library = lib;
  if (sink.hasErrors() || !s.script) {
    std::fprintf(stderr, "anim_bench: scene does not load:\n%s", sink.formatAll().c_str());
    std::exit(1);
  }
  return s;
}

void BM_Frame(benchmark::State& state) {
  static const Scene scene = makeScene();
  Runtime rt(scene.library);
  rt.load(*scene.script);
  rt.advanceTo(1.0);  // every action past its fade in
  if (rt.activeInstances() != kActions) state.SkipWithError("not every action is playing");
  double t = 1.0;
  std::size_t heap_before = bench::heapLive();
  for (auto _ : state) {
    t += kFrame;
    rt.advanceTo(t);
    benchmark::DoNotOptimize(rt.weights().data());
    benchmark::ClobberMemory();
  }
  state.counters["heap_growth_bytes"] = static_cast<double>(bench::heapLive() - heap_before);
}
BENCHMARK(BM_Frame);

void BM_Baseline(benchmark::State& state) {
  std::vector<float> src(static_cast<std::size_t>(kActions) * kBle);
  for (std::size_t i = 0; i < src.size(); ++i) src[i] = static_cast<float>(i % 17) * 0.01f;
  std::vector<float> out(kBle);
  for (auto _ : state) {
    benchmark::DoNotOptimize(src.data());
    std::fill(out.begin(), out.end(), 0.0f);
    for (int a = 0; a < kActions; ++a)
      for (int e = 0; e < kBle; ++e) out[static_cast<std::size_t>(e)] += src[static_cast<std::size_t>(a * kBle + e)];
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_Baseline);

// Keeps each benchmark's time per iteration for the summary.
class Recorder : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (!r.error_occurred) ns_[r.benchmark_name()] = r.GetAdjustedRealTime() * toNs(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }
  double ns(const std::string& name) const {
    auto it = ns_.find(name);
    return it == ns_.end() ? 0.0 : it->second;
  }

 private:
  static double toNs(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kNanosecond:
        return 1.0;
      case benchmark::kMicrosecond:
        return 1e3;
      case benchmark::kMillisecond:
        return 1e6;
      case benchmark::kSecond:
        return 1e9;
    }
    return 1.0;
  }
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Recorder recorder;
  benchmark::RunSpecifiedBenchmarks(&recorder);
  double frame = recorder.ns("BM_Frame"), base = recorder.ns("BM_Baseline");
  if (frame > 0 && base > 0) {
    std::printf(
        "\nanimator frame (%d groups, %d actions x %d entries, %d expressions): %.3f us (target < 5 us: %s)\n"
        "baseline (sum of %d x %d floats): %.3f us; frame / baseline = %.1f\n",
        kGroups, kActions, kEntries, kBle, frame / 1e3, frame < 5e3 ? "met" : "MISSED", kActions, kBle, base / 1e3,
        frame / base);
  }
  benchmark::Shutdown();
  return 0;
}
