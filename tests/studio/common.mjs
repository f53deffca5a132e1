// Shared by the studio tests: paths from the command line, running `iface`, the sample scene.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';

export function options() {
  const a = process.argv.slice(2);
  const get = (n) => {
    const i = a.indexOf(n);
    return i >= 0 ? a[i + 1] : undefined;
  };
  const o = { iface: get('--iface'), web: get('--web'), head: get('--head'), source: get('--source') };
  for (const [k, v] of Object.entries(o)) if (!v) fail(`usage: missing --${k}`);
  const wasm = path.join(o.web, 'iface_anim.wasm');
  if (!fs.existsSync(wasm))
    fail(`${wasm} was not built: install Debian's emscripten (em++) and build again (scripts/setup does both)`);
  o.anim = path.join(o.source, 'samples/anim');
  o.tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'iface-studio-'));
  return o;
}

export function fail(msg) {
  console.error(`FAIL: ${msg}`);
  process.exit(1);
}

export function check(cond, msg) {
  if (!cond) fail(msg);
  console.log(`ok: ${msg}`);
}

export function iface(o, args, input) {
  return execFileSync(o.iface, args, { encoding: 'utf8', input, maxBuffer: 1 << 28, stdio: ['pipe', 'pipe', 'pipe'] });
}

// The sample head's rig (extracted once per test into its temporary folder).
export function rig(o) {
  const out = path.join(o.tmp, 'head.rig');
  if (!fs.existsSync(out)) iface(o, ['extract', '--dir', o.head, '-o', out]);
  return out;
}

// The demo scene's files: expression sets first, then every action file (sorted), the script.
export function demoFiles(o) {
  const acts = fs.readdirSync(o.anim).filter((f) => f.endsWith('.act')).sort().map((f) => path.join(o.anim, f));
  return { expressions: [path.join(o.anim, 'expressions.set')], actions: acts, script: path.join(o.anim, 'demo.script') };
}

export function animArgs(files) {
  const a = [];
  for (const f of files.expressions) a.push('--expressions', f);
  for (const f of files.actions) a.push('--actions', f);
  return a;
}

// `iface weights --csv` parsed: {names, rows: [[time, w...]]}.
export function nativeWeights(o, rigFile, files, scriptFile, fps, duration) {
  const args = ['weights', rigFile, ...animArgs(files), '--script', scriptFile, '--fps', String(fps), '--csv'];
  if (duration !== undefined) args.push('--duration', String(duration));
  const lines = iface(o, args).trim().split('\n');
  return { names: lines[0].split(',').slice(1), rows: lines.slice(1).map((l) => l.split(',').map(Number)) };
}
