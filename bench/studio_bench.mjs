// Studio benchmark (docs/studio.md): the WebAssembly animator's frame against the native one,
// measured in the same run on the scene of bench/anim_bench.cpp (5 groups, 20 playing actions of
// 5 entries, 100 BLE expressions; its text is generated here the same way), plus the module's size
// gzipped, the size of a site `iface studio` writes, and the page's frame rate in headless
// Chromium with the sample head (software WebGL: a floor, not what a GPU gives).
// Targets: WASM frame within 3x native and under 20 us; module under 300 KB gzipped.
//
// usage: node bench/studio_bench.mjs BUILD_DIR   (after building; run by hand, not by the tests)
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import zlib from 'node:zlib';
import { execFileSync, spawn } from 'node:child_process';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const build = path.resolve(process.argv[2] || path.join(root, 'build'));
const web = path.join(build, 'web');
const { loadAnimator } = await import(pathToFileURL(path.join(web, 'animator.mjs')));
const wasm = await loadAnimator({ wasmBinary: fs.readFileSync(path.join(web, 'iface_anim.wasm')) });

// ---- the anim_bench scene (bench/anim_bench.cpp makeScene) ---------------------------------------
const kBle = 100, kGroups = 5, kActions = 20, kEntries = 5, kTerms = 10;
const ble = Array.from({ length: kBle }, (_, i) => `e${i}`);
let set = '';
for (let x = 0; x < kActions; x++) {
  set += `x${x} =`;
  for (let k = 0; k < kTerms; k++) set += `${k ? ' +' : ''} 0.${1 + ((x + k) % 9)}*e${(x * 7 + k * 11) % kBle}`;
  set += '\n';
}
const curves = ['sine 0.5 0.3 0 0.2', 'noise 0.7 0.5', 'spline 0 0 1 1 2 -0.5 3 0.3 4 0', 'impulse 3 1 0.3', 'constant 0.4'];
let acts = '';
for (let a = 0; a < kActions; a++) {
  acts += `Action A${a} 0.5 inf 0.5\n`;
  for (let e = 0; e < kEntries; e++) acts += `${e % 2 === 0 ? `x${(a + e) % kActions}` : `e${(a * 13 + e) % kBle}`} 0 0.2 inf 0 ${curves[e]}\n`;
}
const alphas = ['0', '0.2', '0', '0.5', '0.1'];
let script = '';
for (let g = 0; g < kGroups; g++) script += `group g${g} alpha ${alphas[g]}\n`;
for (let a = 0; a < kActions; a++) script += `at 0 start A${a} in g${a % kGroups}\n`;
const an = wasm.create(ble);
if (!an.loadExpressions(set).ok || !an.loadActions(acts).ok || !an.loadScript(script).ok) throw new Error('scene does not load');
an.advanceTo(1);
if (an.activeInstances !== kActions) throw new Error('not every action is playing');

// Best of 5 runs of 200000 frames (1/60 s apart), wall and CPU time.
const frames = 200000;
let t = 1, bestWall = Infinity, bestCpu = Infinity;
for (let run = 0; run < 5; run++) {
  const c0 = process.cpuUsage(), w0 = process.hrtime.bigint();
  for (let i = 0; i < frames; i++) {
    t += 1 / 60;
    an.advanceTo(t);
  }
  const wall = Number(process.hrtime.bigint() - w0) / 1e3 / frames;
  const c = process.cpuUsage(c0);
  bestWall = Math.min(bestWall, wall);
  bestCpu = Math.min(bestCpu, (c.user + c.system) / frames);
}
// Native, same run: anim_bench's BM_Frame (Google Benchmark JSON: real and CPU time per frame).
const benchJson = path.join(os.tmpdir(), `anim_bench-${process.pid}.json`);
execFileSync(path.join(build, 'bin/anim_bench'), ['--benchmark_filter=BM_Frame', '--benchmark_min_time=1',
  '--benchmark_repetitions=3', `--benchmark_out=${benchJson}`, '--benchmark_out_format=json'], { stdio: 'ignore' });
// (aggregate rows may carry NaN counters, which JSON has no word for)
const nativeOut = JSON.parse(fs.readFileSync(benchJson, 'utf8').replace(/\bNaN\b/g, 'null'));
fs.rmSync(benchJson);
const runs = nativeOut.benchmarks.filter((b) => b.run_type === 'iteration');
const unit = { ns: 1e-3, us: 1, ms: 1e3 };
const nativeWall = Math.min(...runs.map((b) => b.real_time * unit[b.time_unit]));
const nativeCpu = Math.min(...runs.map((b) => b.cpu_time * unit[b.time_unit]));
const ratioWall = bestWall / nativeWall, ratioCpu = bestCpu / nativeCpu;
console.log(`WASM frame (Node ${process.version}): ${bestWall.toFixed(3)} us wall, ${bestCpu.toFixed(3)} us CPU (best of 5 x ${frames} frames)`);
console.log(`native frame (anim_bench BM_Frame, same run, best of 3): ${nativeWall.toFixed(3)} us wall, ${nativeCpu.toFixed(3)} us CPU`);
console.log(`WASM / native: ${ratioCpu.toFixed(2)} CPU, ${ratioWall.toFixed(2)} wall (target within 3x: ${ratioCpu <= 3 ? 'met' : 'MISSED'}; ` +
  `under 20 us: ${bestCpu < 20 ? 'met' : 'MISSED'}); load average ${os.loadavg()[0].toFixed(1)}`);

// ---- sizes -------------------------------------------------------------------------------------
const wasmBytes = fs.readFileSync(path.join(web, 'iface_anim.wasm'));
const glue = fs.readFileSync(path.join(web, 'iface_anim.mjs'));
const gz = zlib.gzipSync(wasmBytes, { level: 9 }).length, gzGlue = zlib.gzipSync(glue, { level: 9 }).length;
console.log(`module: iface_anim.wasm ${(wasmBytes.length / 1024).toFixed(1)} KB (${(gz / 1024).toFixed(1)} KB gzipped; ` +
  `target < 300 KB: ${gz < 300 * 1024 ? 'met' : 'MISSED'}), glue iface_anim.mjs ${(glue.length / 1024).toFixed(1)} KB (${(gzGlue / 1024).toFixed(1)} KB gzipped)`);
const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'iface-studio-bench-'));
const iface = path.join(build, 'bin/iface');
const rig = path.join(tmp, 'head.rig');
execFileSync(iface, ['extract', '--dir', path.join(build, 'samples/head'), '-o', rig], { stdio: 'ignore' });
const anim = path.join(root, 'samples/anim');
const args = ['--expressions', path.join(anim, 'expressions.set'), ...fs.readdirSync(anim).filter((f) => f.endsWith('.act')).sort().flatMap((f) => ['--actions', path.join(anim, f)]),
  '--script', path.join(anim, 'demo.script')];
const site = path.join(tmp, 'site');
execFileSync(iface, ['studio', rig, ...args, '-o', site], { stdio: 'ignore' });
let siteBytes = 0, siteGz = 0;
const walk = (d) => fs.readdirSync(d, { withFileTypes: true }).forEach((e) => {
  const p = path.join(d, e.name);
  if (e.isDirectory()) walk(p);
  else {
    const b = fs.readFileSync(p);
    siteBytes += b.length;
    siteGz += zlib.gzipSync(b, { level: 9 }).length;
  }
});
walk(site);
console.log(`site of the sample head: ${(siteBytes / 1024).toFixed(0)} KB (${(siteGz / 1024).toFixed(0)} KB gzipped file by file)`);

// ---- page frame rate -------------------------------------------------------------------------------
const port = 20000 + (process.pid % 20000);
const server = spawn(iface, ['studio', rig, ...args, '-o', site, '--serve', '--port', String(port)], { stdio: ['ignore', 'pipe', 'ignore'] });
await new Promise((r) => server.stdout.on('data', (d) => String(d).includes('serving') && r()));
const { chromium } = await import(pathToFileURL(path.join(root, 'tools/node/node_modules/playwright-core/index.mjs')));
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--disable-dev-shm-usage'] });
try {
  const page = await (await browser.newContext({ viewport: { width: 1600, height: 1000 } })).newPage();
  await page.goto(`http://127.0.0.1:${port}/?ws=0`);
  await page.waitForFunction(() => window.studio && window.studio.ready, null, { timeout: 60000 });
  const fps = await page.evaluate(() => new Promise((r) => {
    const f0 = window.studio.frames, t0 = performance.now();
    setTimeout(() => r(((window.studio.frames - f0) * 1000) / (performance.now() - t0)), 5000);
  }));
  console.log(`page frame rate, sample head playing the demo, headless Chromium (SwiftShader, ${os.cpus().length} cores): ${fps.toFixed(1)} frames/s`);
  // STUDIO_SHOT=FILE: a picture of the page for the docs (docs/studio.png): the demo at 21 s, paused.
  if (process.env.STUDIO_SHOT) {
    await page.goto(`http://127.0.0.1:${port}/?ws=0&t=21&play=0`);
    await page.waitForFunction(() => window.studio && window.studio.ready && window.studio.frames > 2, null, { timeout: 60000 });
    await page.screenshot({ path: process.env.STUDIO_SHOT });
  }
} finally {
  await browser.close();
  server.kill('SIGTERM');
  fs.rmSync(tmp, { recursive: true, force: true });
}
