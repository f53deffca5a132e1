// iface studio: the paper's real-time system in a web browser (Wey & Zuffo 2000, sections 3-5: the
// expression modeler, the layered groups, the script, the "AI program" as director). Writes a
// self-contained static site: the rig as a glb (the glTF exporter's morph targets and nodes), the
// animation texts, the script's sounds, the WebAssembly animator built from the native sources
// (src/wasm), three.js (copied from tools/node at build time) and the page (web/). With --serve it also serves the site
// on 127.0.0.1 and relays live command lines between WebSocket clients and the page
// (docs/studio.md). civetweb (MIT) is the server: Debian 12's cpp-httplib 0.11 has no WebSocket
// server, and one library for both routes is simpler than an HTTP server plus a hand-made RFC 6455
// layer.
#include <civetweb.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "cli/anim_common.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "exporters/gltf/gltf.h"
#include "iface/base/file_io.h"
#include "iface/speech/speech.h"
#include "parsers/anim/script_parser.h"

namespace iface::cli {

namespace fs = std::filesystem;

namespace {

// The files of the page (build/web, assembled by web/CMakeLists.txt), relative to the web folder.
const char* const kSiteFiles[] = {
    "index.html", "studio.js", "studio.css", "animator.mjs", "iface_anim.mjs", "iface_anim.wasm",
    "three/three.module.min.js", "three/three.core.min.js", "three/addons/loaders/GLTFLoader.js",
    "three/addons/utils/BufferGeometryUtils.js", "three/LICENSE"};

std::string webDir() {
  if (const char* env = std::getenv("IFACE_WEB_DIR"); env && *env) return env;
  return IFACE_WEB_DIR;
}

nlohmann::json vec3(const Vec3& v) { return {v.x, v.y, v.z}; }
nlohmann::json quat(const Quat& q) { return {q.x, q.y, q.z, q.w}; }

// A text file of the scene, as the page gets it.
nlohmann::json textFile(const std::string& path, const std::string& name, bool& ok) {
  Result<std::string> text = readFile(path);
  if (!text) {
    std::fprintf(stderr, "%s: error: cannot read: %s\n", path.c_str(), text.error().c_str());
    ok = false;
    return {};
  }
  return {{"file", path}, {"name", name}, {"text", *text}};
}

// ---- the server ---------------------------------------------------------------------------------

std::atomic<bool> g_stop{false};
extern "C" void onSignal(int) { g_stop = true; }

// The WebSocket route /live: a connection with ?role=page is a studio page; any other is a
// director. A director's text frames are command lines (several per frame allowed); each goes to
// the newest page as {"id", "line"}, and the page's answer {"id", "ok", "time", "diagnostics"} goes
// back to that director without the id. The page runs the lines with the WebAssembly animator (the
// same parser as `iface live`), so a bad line is answered with its diagnostics and the stream goes on.
struct Relay {
  std::mutex mutex;
  std::vector<mg_connection*> pages;
  std::map<long long, mg_connection*> directors;
  std::map<const mg_connection*, long long> id_of;
  long long next_id = 1;
  // The site's own origins (127.0.0.1 and localhost at the port): a browser page from elsewhere may
  // not connect. Not the request's Host: a page of another site whose name resolves to 127.0.0.1
  // (DNS rebinding) would pass that.
  std::vector<std::string> origins;

  void send(mg_connection* c, const std::string& s) { mg_websocket_write(c, MG_WEBSOCKET_OPCODE_TEXT, s.data(), s.size()); }
};

int wsConnect(const mg_connection* conn, void* data) {
  auto* relay = static_cast<Relay*>(data);
  // Programs send no Origin; browsers do, and only the studio's own pages may drive the face.
  const char* origin = mg_get_header(conn, "Origin");
  if (origin && std::find(relay->origins.begin(), relay->origins.end(), origin) == relay->origins.end()) return 1;
  return 0;
}

void wsReady(mg_connection* conn, void* data) {
  auto* relay = static_cast<Relay*>(data);
  const mg_request_info* ri = mg_get_request_info(conn);
  bool page = ri->query_string && std::string(ri->query_string).find("role=page") != std::string::npos;
  std::lock_guard<std::mutex> lock(relay->mutex);
  if (page) {
    relay->pages.push_back(conn);
  } else {
    long long id = relay->next_id++;
    relay->directors[id] = conn;
    relay->id_of[conn] = id;
  }
}

int wsData(mg_connection* conn, int bits, char* data, std::size_t len, void* cbdata) {
  auto* relay = static_cast<Relay*>(cbdata);
  int opcode = bits & 0xf;
  if (opcode == MG_WEBSOCKET_OPCODE_CONNECTION_CLOSE) return 0;
  if (opcode != MG_WEBSOCKET_OPCODE_TEXT) return 1;
  std::string text(data, len);
  std::lock_guard<std::mutex> lock(relay->mutex);
  auto me = relay->id_of.find(conn);
  if (me == relay->id_of.end()) {
    // From a page: an answer for a director.
    nlohmann::json msg = nlohmann::json::parse(text, nullptr, false);
    if (!msg.is_object() || !msg.contains("id") || !msg["id"].is_number_integer()) return 1;
    auto d = relay->directors.find(msg["id"].get<long long>());
    if (d == relay->directors.end()) return 1;
    msg.erase("id");
    relay->send(d->second, msg.dump());
    return 1;
  }
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    start = end + 1;
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (relay->pages.empty()) {
      nlohmann::json err = {{"ok", false},
                            {"diagnostics", {{{"severity", "error"}, {"line", 0}, {"column", 0},
                                              {"message", "no studio page is connected to this server"}}}}};
      relay->send(conn, err.dump());
      continue;
    }
    relay->send(relay->pages.back(), nlohmann::json{{"id", me->second}, {"line", line}}.dump());
  }
  return 1;
}

void wsClose(const mg_connection* conn, void* data) {
  auto* relay = static_cast<Relay*>(data);
  std::lock_guard<std::mutex> lock(relay->mutex);
  std::erase(relay->pages, conn);
  if (auto it = relay->id_of.find(conn); it != relay->id_of.end()) {
    relay->directors.erase(it->second);
    relay->id_of.erase(it);
  }
}

// The path an include names, beside the including file (as it is when absolute): the key under
// which the page's module finds the included text (src/wasm/anim_api.cpp, Animator::includes).
std::string studioIncludeKey(const std::string& path, const std::string& including) {
  std::size_t slash = including.find_last_of('/');
  return path.empty() || path[0] == '/' || slash == std::string::npos ? path : including.substr(0, slash + 1) + path;
}

// A sound of the script, as the site carries it.
struct SiteSound {
  std::string path;  // as the script resolves it (beside the script)
  std::string name;  // in the site's sounds/
  double seconds = 0;
};

int serve(const std::string& site, int port) {
  Relay relay;
  relay.origins = {"http://127.0.0.1:" + std::to_string(port), "http://localhost:" + std::to_string(port)};
  std::string ports = "127.0.0.1:" + std::to_string(port);  // loopback only
  const char* options[] = {"document_root", site.c_str(), "listening_ports", ports.c_str(), "num_threads", "8",
                           "enable_directory_listing", "no",
                           // ES modules must be served as JavaScript (browsers refuse text/plain).
                           "extra_mime_types", ".mjs=text/javascript,.wasm=application/wasm,.glb=model/gltf-binary",
                           nullptr};
  mg_callbacks callbacks{};
  mg_init_library(0);
  mg_context* ctx = mg_start(&callbacks, nullptr, options);
  if (!ctx) {
    std::fprintf(stderr, "iface studio: error: cannot serve on 127.0.0.1:%d (port in use?)\n", port);
    mg_exit_library();
    return kExitError;
  }
  mg_set_websocket_handler(ctx, "/live", wsConnect, wsReady, wsData, wsClose, &relay);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  std::printf("iface studio: serving %s on http://127.0.0.1:%d/ (WebSocket ws://127.0.0.1:%d/live); Ctrl-C stops\n",
              site.c_str(), port, port);
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  mg_stop(ctx);
  mg_exit_library();
  return kExitOk;
}

// `--serve [PORT]`: the word after --serve is its port when it is a number (digits only), so
// `--serve 9000` is `--serve --port 9000`; `--serve=9000` is the same. Rewritten here before the
// shared parser, which has no options with optional values.
std::vector<std::string> serveWithPort(int argc, char** argv) {
  std::vector<std::string> out;
  auto digits = [](const std::string& s) { return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos; };
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") {
      for (; i < argc; ++i) out.emplace_back(argv[i]);
      break;
    }
    if (a.rfind("--serve=", 0) == 0) {
      out.emplace_back("--serve");
      out.emplace_back("--port");
      out.push_back(a.substr(8));
    } else if (a == "--serve" && i + 1 < argc && digits(argv[i + 1])) {
      out.emplace_back("--serve");
      out.emplace_back("--port");
      out.emplace_back(argv[++i]);
    } else {
      out.push_back(std::move(a));
    }
  }
  return out;
}

}  // namespace

int runStudio(int argc_in, char** argv_in) {
  std::vector<std::string> words = serveWithPort(argc_in, argv_in);
  std::vector<char*> argv_rewritten;
  for (std::string& w : words) argv_rewritten.push_back(w.data());
  int argc = static_cast<int>(argv_rewritten.size());
  char** argv = argv_rewritten.data();
  std::vector<OptionSpec> opts = animationOptions(false);
  opts.push_back({"--script", "", true, false, "FILE", "a scene script the page opens (groups and timed commands)"});
  opts.push_back({"--output", "-o", true, false, "SITE", "the folder to write the site into (created if needed)"});
  opts.push_back({"--serve", "", false, false, "",
                  "serve the site on 127.0.0.1 (WebSocket /live for live commands); `--serve PORT` (or --serve=PORT) "
                  "picks the port"});
  opts.push_back({"--port", "", true, false, "PORT", "the port --serve listens on (default 8080; the same as --serve PORT)"});
  Args args("studio", "RIG --actions FILE... [--expressions FILE...] [--script FILE] -o SITE [--serve [PORT]]",
            "Writes a self-contained web site that draws the face with three.js and animates it with the\n"
            "animator compiled to WebAssembly: the modeler (a slider per expression, save as an expression\n"
            "set line), the layers (groups, alpha, order, actions started and stopped live), a script editor\n"
            "with errors as you type, play / pause / scrub, a live weights plot. The sounds the script starts\n"
            "(`start ACTION in GROUP sound FILE`) are copied in and play in step with the face (WebAudio).\n"
            "Nothing is fetched from the\n"
            "network. --serve serves it on 127.0.0.1; programs send live command lines (the `iface live`\n"
            "syntax) to ws://127.0.0.1:PORT/live and get each line's diagnostics back. See docs/studio.md.",
            opts);
  if (!args.parse(argc, argv)) return kExitUsage;
  if (args.helpRequested()) return kExitOk;
  if (!args.has("--output")) return args.usageError("-o SITE is required");
  int port = 8080;
  if (args.has("--port")) {
    auto p = parseCount(args.get("--port"));
    if (!p || *p < 1 || *p > 65535) return args.usageError("the port (--serve PORT or --port PORT) must be a number 1..65535");
    port = static_cast<int>(*p);
  }
  if (args.has("--port") && !args.has("--serve")) return args.usageError("--port is for --serve");
  const std::string web = webDir();
  for (const char* f : kSiteFiles) {
    if (!fs::exists(fs::path(web) / f)) {
      std::fprintf(stderr,
                   "%s: error: the studio's web files are incomplete (%s is missing): build the iface_wasm and "
                   "iface_web targets (scripts/setup installs emscripten and the npm packages)\n",
                   web.c_str(), f);
      return kExitError;
    }
  }
  AnimationInputs in;
  bool usage = false;
  if (!loadAnimationInputs(args, false, in, &usage)) return usage ? kExitUsage : kExitError;

  // The script's sounds (`start ACTION in GROUP sound FILE`): the page plays them through WebAudio
  // on the animation's clock (docs/studio.md). Each is read first as `iface bake` reads it
  // (libsndfile), so a sound the page could not play is an error naming it and the script line
  // that names it, before anything is written.
  std::vector<SiteSound> sounds;
  if (in.animation->script) {
    std::set<std::string> seen, sound_names;
    for (const anim::SoundCue& c : anim::soundCues(*in.animation->script, *in.animation->library)) {
      if (!seen.insert(c.path).second) continue;
      Result<speech::RawAudio> audio = speech::loadAudioRaw(c.path);
      if (!audio) {
        std::fprintf(stderr, "%s\n", audio.error().c_str());  // names the file: "PATH: error: ..."
        DiagnosticSink where;
        where.note(c.loc, "the sound of '" + c.action + "' is named here");
        printDiagnostics(where);
        return kExitError;
      }
      std::string name = fs::path(c.path).filename().string();
      for (int k = 2; sound_names.count(name); ++k)
        name = fs::path(c.path).stem().string() + "-" + std::to_string(k) + fs::path(c.path).extension().string();
      sound_names.insert(name);
      double seconds = audio->rate > 0 ? static_cast<double>(audio->samples.size()) / audio->rate : 0.0;
      sounds.push_back({c.path, name, seconds});
    }
  }

  const fs::path site = args.get("--output");
  std::error_code ec;
  fs::create_directories(site / "three/addons/loaders", ec);
  fs::create_directories(site / "three/addons/utils", ec);
  fs::create_directories(site / "files", ec);
  if (ec) {
    std::fprintf(stderr, "%s: error: cannot create the folder: %s\n", site.c_str(), ec.message().c_str());
    return kExitError;
  }
  std::uintmax_t bytes = 0;
  for (const char* f : kSiteFiles) {
    fs::copy_file(fs::path(web) / f, site / f, fs::copy_options::overwrite_existing, ec);
    if (ec) {
      std::fprintf(stderr, "%s: error: cannot write: %s\n", (site / f).c_str(), ec.message().c_str());
      return kExitError;
    }
    bytes += fs::file_size(site / f, ec);
  }

  // The face: the rig's canonical face with one morph target per expression, no animation.
  DiagnosticSink sink;
  GltfOptions go;
  std::string glb;
  if (!rigToGltf(*in.rig, static_cast<const BakedAnimation*>(nullptr), go, glb, nullptr, sink) || sink.hasErrors()) {
    printDiagnostics(sink);
    return kExitError;
  }
  printDiagnostics(sink, true);
  if (Result<void> written = writeFile((site / "face.glb").string(), glb); !written) {
    std::fprintf(stderr, "%s: error: %s\n", (site / "face.glb").c_str(), written.error().c_str());
    return kExitError;
  }
  bytes += glb.size();

  // What the page needs besides the glb: the BLE, the texts, and the rigid changes (the page poses
  // the glb's nodes as FaceRig::pose does; the morph targets carry the vertex offsets).
  nlohmann::json scene;
  scene["ble"] = in.rig->expressionNames();
  bool ok = true;
  scene["expressions"] = nlohmann::json::array();
  scene["actions"] = nlohmann::json::array();
  scene["files"] = nlohmann::json::array();
  std::set<std::string> names;
  auto add = [&](const std::string& path, const char* key) {
    std::string name = fs::path(path).filename().string();
    for (int k = 2; names.count(name); ++k) name = fs::path(path).stem().string() + "-" + std::to_string(k) + fs::path(path).extension().string();
    names.insert(name);
    nlohmann::json f = textFile(path, name, ok);
    if (!ok) return f;
    if (Result<void> written = writeFile((site / "files" / name).string(), f["text"].get<std::string>()); !written) {
      std::fprintf(stderr, "iface studio: error: %s\n", written.error().c_str());
      ok = false;
      return f;
    }
    scene["files"].push_back({{"file", path}, {"name", name}});
    if (key) scene[key].push_back(f);
    return f;
  };
  for (const std::string& f : args.all("--expressions")) add(f, "expressions");
  for (const std::string& f : args.all("--actions")) add(f, "actions");
  scene["script"] = args.has("--script") ? add(args.get("--script"), nullptr) : nlohmann::json();
  if (!ok) return kExitError;
  // The files the script includes (and theirs), so the page plays the same scene: read again here
  // through the resolver `iface weights` uses, and keyed as the page's module looks them up.
  scene["includes"] = nlohmann::json::array();
  if (args.has("--script")) {
    std::map<std::string, std::string> included;
    anim::IncludeReader real = anim::resolverIncludeReader(in.resolver);
    anim::IncludeReader recording = [&](const std::string& path, const std::string& including) -> Result<anim::IncludedFile> {
      Result<anim::IncludedFile> r = real(path, including);
      if (!r) return r;
      std::string key = studioIncludeKey(path, including);
      included[key] = r->text;
      return anim::IncludedFile{key, r->text};
    };
    DiagnosticSink again;  // parsed without errors a moment ago
    anim::parseScript(scene["script"]["text"].get<std::string>(), args.get("--script"), again, recording);
    for (const auto& [name, text] : included) scene["includes"].push_back({{"name", name}, {"text", text}});
  }
  std::map<std::uint32_t, std::uint32_t> used;  // rig transform -> index in scene.transforms
  nlohmann::json transforms = nlohmann::json::array(), rigid = nlohmann::json::array();
  for (const Expression& ex : in.rig->expressions()) {
    nlohmann::json list = nlohmann::json::array();
    for (const RigidDelta& r : ex.rigid) {
      auto [it, fresh] = used.emplace(r.transform, static_cast<std::uint32_t>(used.size()));
      if (fresh) {
        const RigTransform& t = in.rig->transforms()[r.transform];
        if (t.key.find_first_of(".#[") != std::string::npos)
          std::fprintf(stderr, "iface studio: warning: transform '%s' has no DEF name: the page cannot find its glTF node, "
                       "so its rigid changes are not shown\n", t.key.c_str());
        bool split = std::fabs(std::fabs(t.scale_orientation.w) - 1) > 1e-7;
        transforms.push_back({{"name", t.key}, {"split", split}, {"translation", vec3(t.translation)},
                              {"rotation", quat(t.rotation)}, {"scale", vec3(t.scale)}, {"center", vec3(t.center)},
                              {"scaleOrientation", quat(t.scale_orientation)}});
      }
      list.push_back({{"transform", it->second}, {"translation", vec3(r.translation)}, {"axis", vec3(r.axis)},
                      {"angle", r.angle}, {"scale", vec3(r.scale_ratio)}});
    }
    rigid.push_back(list);
  }
  scene["transforms"] = transforms;
  scene["rigid"] = rigid;

  // The script's sounds, copied into sounds/ so the site stays self-contained.
  scene["sounds"] = nlohmann::json::array();
  for (const SiteSound& snd : sounds) {
    fs::create_directories(site / "sounds", ec);
    fs::copy_file(snd.path, site / "sounds" / snd.name, fs::copy_options::overwrite_existing, ec);
    if (ec) {
      std::fprintf(stderr, "%s: error: cannot write: %s\n", (site / "sounds" / snd.name).c_str(), ec.message().c_str());
      return kExitError;
    }
    bytes += fs::file_size(site / "sounds" / snd.name, ec);
    scene["sounds"].push_back({{"path", snd.path}, {"url", "sounds/" + snd.name}, {"duration", snd.seconds}});
  }
  std::string json = scene.dump();
  if (Result<void> written = writeFile((site / "scene.json").string(), json); !written) {
    std::fprintf(stderr, "%s: error: %s\n", (site / "scene.json").c_str(), written.error().c_str());
    return kExitError;
  }
  bytes += json.size();
  std::fprintf(stderr, "iface studio: %zu expressions, %zu actions -> %s (%.1f KB)\n", in.rig->expressionNames().size(),
               in.animation->library->size(), site.c_str(), static_cast<double>(bytes) / 1024.0);
  if (!args.has("--serve")) return kExitOk;
  return serve(fs::absolute(site).string(), port);
}

}  // namespace iface::cli
