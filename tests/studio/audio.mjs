// Speech in the studio page (docs/studio.md, "Speech"): a scene script starts a lip-sync action with
// its sound; in headless Chromium the page plays the sound through WebAudio on the animation's
// clock. Measured here, apart from the page's own bookkeeping:
// - when each beep of the sound really comes out of the page's audio graph (an AudioWorklet tap
//   written in this test finds the onsets, in context sample frames), turned into scene time by the
//   page's clock: it must be the beep's time in the file plus the cue's time, within a frame (1/30 s),
//   after play, after pause and play, after a seek with the scrub bar and with ←, and for a live
//   command that starts the action with its sound;
// - nothing sounds while paused;
// - the face drawn at each frame has, within 1e-6, the weights native `iface weights --at` gives
//   at the cue time plus the sound's position at that frame.
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { spawn } from 'node:child_process';
import { pathToFileURL } from 'node:url';
import { options, check, fail, rig, iface } from './common.mjs';

const o = options();
const { chromium } = await import(pathToFileURL(path.resolve(o.source, 'tools/node/node_modules/playwright-core/index.mjs')));
const rigFile = rig(o);
const kFrame = 1 / 30; // the sync tolerance: one frame at 30 fps. Unit: seconds.

// The sound: 8 s of silence with 40 ms beeps (880 Hz) every 0.5 s from 0.2 s, 16-bit mono WAV at
// 22050 Hz (the context resamples it), written from the RIFF layout here.
const rate = 22050; // Unit: hertz.
const beeps = Array.from({ length: 16 }, (_, k) => 0.2 + 0.5 * k); // beep onsets in the file. Unit: seconds.
const kBeep = 0.04; // Unit: seconds.
const pcm = new Int16Array(8 * rate);
for (const b of beeps)
  for (let i = 0; i < kBeep * rate; i++) pcm[Math.round(b * rate) + i] = Math.round(0.8 * 32767 * Math.sin((2 * Math.PI * 880 * i) / rate));
const wav = Buffer.alloc(44 + pcm.byteLength);
wav.write('RIFF', 0);
wav.writeUInt32LE(36 + pcm.byteLength, 4);
wav.write('WAVEfmt ', 8);
wav.writeUInt32LE(16, 16);
wav.writeUInt16LE(1, 20); // PCM
wav.writeUInt16LE(1, 22); // mono
wav.writeUInt32LE(rate, 24);
wav.writeUInt32LE(rate * 2, 28);
wav.writeUInt16LE(2, 32);
wav.writeUInt16LE(16, 34);
wav.write('data', 36);
wav.writeUInt32LE(pcm.byteLength, 40);
Buffer.from(pcm.buffer).copy(wav, 44);
fs.writeFileSync(path.join(o.tmp, 'beeps.wav'), wav);

// The mouth: `iface lipsync` on a line of text (the duration model), over the sample head's
// mouth positions; the script says it with the sound at 0.5 s.
const cue = 0.5; // Unit: seconds.
fs.writeFileSync(path.join(o.tmp, 'line.txt'), 'Bob made a map of the moon.\n');
const act = path.join(o.tmp, 'say.act');
iface(o, ['lipsync', '--text', path.join(o.tmp, 'line.txt'), '-o', act, '--name', 'Say', '--quiet']);
const scriptFile = path.join(o.tmp, 'say.script');
fs.writeFileSync(scriptFile, `group lips alpha 0\nat ${cue} start Say in lips sound beeps.wav\nend 10\n`);
const animFiles = ['--expressions', path.join(o.anim, 'expressions.set'), '--actions', act];

const port = await new Promise((resolve) => {
  const s = net.createServer().listen(0, '127.0.0.1', () => {
    const p = s.address().port;
    s.close(() => resolve(p));
  });
});
const site = path.join(o.tmp, 'site');
// `--serve PORT`: the port right after --serve.
const server = spawn(o.iface, ['studio', rigFile, ...animFiles, '--script', scriptFile, '-o', site, '--serve', String(port)],
  { stdio: ['ignore', 'pipe', 'pipe'] });
let serverErr = '';
server.stderr.on('data', (d) => (serverErr += d));
await new Promise((resolve, reject) => {
  let out = '';
  server.stdout.on('data', (d) => {
    out += d;
    if (out.includes('serving')) resolve();
  });
  server.on('exit', (c) => reject(new Error(`iface studio exited (${c}): ${serverErr}`)));
  setTimeout(() => reject(new Error('iface studio did not start serving in 30 s')), 30000);
});
check(fs.readFileSync(path.join(site, 'sounds/beeps.wav')).equals(wav), 'the site carries the sound (sounds/beeps.wav, the same bytes)');
const url = `http://127.0.0.1:${port}/`;

// The onset finder, in the audio rendering thread: a beep starts at the first sample above 0.1
// after at least 10 ms below it; reported as a context sample frame (currentFrame + index). Every
// 1024 frames it also reports how far it has listened, so the page knows when every onset before
// a moment has arrived (a MessagePort delivers in order).
const tapCode = `class Tap extends AudioWorkletProcessor {
  constructor() { super(); this.quiet = 1e9; this.marked = 0; }
  process(inputs) {
    const ch = inputs[0] && inputs[0][0];
    const n = ch ? ch.length : 128;
    for (let i = 0; ch && i < n; i++) {
      if (Math.abs(ch[i]) > 0.1) {
        if (this.quiet > 0.01 * sampleRate) this.port.postMessage({ onset: currentFrame + i });
        this.quiet = 0;
      } else this.quiet++;
    }
    if (!ch) this.quiet += n;
    if (currentFrame + n - this.marked >= 1024) {
      this.marked = currentFrame + n;
      this.port.postMessage({ mark: this.marked });
    }
    return true;
  }
}
registerProcessor('iface-tap', Tap);`;

let browser;
const errors = [];
try {
  browser = await chromium.launch({
    executablePath: process.env.IFACE_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--disable-dev-shm-usage', '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist', '--autoplay-policy=no-user-gesture-required'],
  });
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 } });
  await context.route('**/*', (r) => (r.request().url().startsWith(url) ? r.continue() : r.abort()));
  const page = await context.newPage();
  page.on('pageerror', (e) => { errors.push(String(e)); console.log(`page error: ${e.stack || e}`); });
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('requestfailed', (r) => errors.push(`request failed: ${r.url()}`));
  await page.goto(`${url}?play=0&ws=0`);
  await page.waitForFunction(() => window.studio && window.studio.ready && window.studio.frames > 2, null, { timeout: 60000 });
  check(errors.length === 0, `the page loads with no console error (${errors.join('; ')})`);
  const state = await page.evaluate(() => ({ state: window.studio.audio.ctx && window.studio.audio.ctx.state, cues: window.studio.audio.cues }));
  check(state.cues.length === 1 && state.cues[0].time === cue && state.cues[0].url === 'sounds/beeps.wav' && state.cues[0].action === 'Say',
    `the page knows the script's sound: ${JSON.stringify(state.cues)}`);
  check(state.state === 'running', `the AudioContext runs (autoplay allowed): ${state.state}`);
  await page.evaluate(async (code) => {
    const a = window.studio.audio;
    await a.ctx.audioWorklet.addModule(URL.createObjectURL(new Blob([code], { type: 'text/javascript' })));
    const tap = new AudioWorkletNode(a.ctx, 'iface-tap');
    window.onsets = [];
    window.listened = 0; // context time up to which every onset has arrived. Unit: seconds.
    tap.port.onmessage = (e) => {
      if ('onset' in e.data) window.onsets.push(e.data.onset / a.ctx.sampleRate);
      else window.listened = e.data.mark / a.ctx.sampleRate;
    };
    a.out.connect(tap);
    const silent = a.ctx.createGain(); // pulls the tap through the graph without adding to the output
    silent.gain.value = 0;
    tap.connect(silent);
    silent.connect(a.ctx.destination);
  }, tapCode);

  const settle = () => page.waitForTimeout(300); // worklet messages still on their way
  const samples = []; // [native time, page weights]
  let worstSync = 0;
  // One stretch of play: `act` starts it, it runs for `length` seconds of scene time and pauses;
  // the beeps heard must be those of the file between where the sound (re)started and the end of
  // the stretch, each within a frame. (Where a pause lands depends on the machine's load: the
  // stretches are measured from where each one starts.)
  let beepsChecked = 0;
  async function stretch(name, act, length, { at = cue, into = samples } = {}) {
    await page.evaluate(() => (window.onsets.length = 0));
    await act();
    check(await page.evaluate(() => window.studio.playing), `${name}: playing`);
    await page.evaluate(() => (window.studio.audio.record = true));
    const src = await page.evaluate(() => window.studio.audio.log[window.studio.audio.log.length - 1]);
    const until = src.scene + length;
    // At `until` (once the tap has reported everything before it) the page itself reads what came
    // out and pauses with the button (a click event on it: playwright's own click first waits for
    // the page to settle, which takes seconds with SwiftShader on a loaded machine).
    const { heard, frames } = await page.evaluate((x) => new Promise((resolve) => {
      const a = window.studio.audio;
      let reached = 0;
      const id = setInterval(() => {
        if (!reached && a.sceneAt(a.ctx.currentTime) >= x) reached = a.ctx.currentTime;
        if (!reached || window.listened < reached) return;
        clearInterval(id);
        const out = { heard: window.onsets.map((g) => ({ g, scene: a.sceneAt(g) })), frames: a.frames.slice() };
        window.pressPlay();
        resolve(out);
      }, 2);
    }), until);
    await settle();
    const clock = await page.evaluate(() => window.studio.audio.clock);
    check(clock === 'audio', `${name}: the animation ran on the AudioContext's clock`);
    // The page's own report: the sound's start in context time, in scene time, against the cue.
    const reported = src.scene - (src.cue + src.offset);
    check(src.cue === at && Math.abs(reported) <= kFrame, `${name}: the page reports the sound at offset ${src.offset.toFixed(3)} s starting at scene ${src.scene.toFixed(4)} s (off by ${(reported * 1000).toFixed(3)} ms)`);
    // The beeps up to `until` (the page may have played on a little before this read).
    // A sound resumed inside a beep sounds at once: that is no beep's onset.
    const cut = beeps.some((b) => b + at <= src.scene && src.scene <= b + at + kBeep);
    // src.scene is where the sound (re)starts: the cue, or the scene time it resumed from. A beep
    // beginning within 5 ms of it may or may not be told apart from the start itself (the tap needs
    // silence before an onset): it is neither expected nor counted when heard.
    const edge = (b) => b <= src.scene + 0.005;
    const nearEdgeBeep = (x) => beeps.some((b) => edge(b + at) && Math.abs(x - (b + at)) <= kFrame);
    const scenes = heard.map((h) => h.scene)
      .filter((x) => x <= until && !(cut && Math.abs(x - src.scene) < 0.002) && !nearEdgeBeep(x));
    const expected = beeps.map((b) => b + at).filter((b) => !edge(b) && b <= until);
    beepsChecked += expected.length;
    if (scenes.length !== expected.length) console.log(JSON.stringify(await page.evaluate(() => ({ log: window.studio.audio.log, sources: window.studio.audio.sources, cues: window.studio.audio.cues, t: window.studio.anim.time, now: window.studio.audio.ctx.currentTime, clock: window.studio.audio.clock }))));
    check(scenes.length === expected.length, `${name}: ${expected.length} beeps heard (${scenes.map((s) => s.toFixed(4)).join(', ')})`);
    expected.forEach((e, k) => {
      const err = scenes[k] - e;
      worstSync = Math.max(worstSync, Math.abs(err));
      check(Math.abs(err) <= kFrame, `${name}: the beep of scene ${e} s comes out at scene ${scenes[k].toFixed(4)} s (${(err * 1000).toFixed(2)} ms)`);
    });
    // The frames drawn after the sound started: their weights against native at the sound's position.
    let n = 0;
    for (const f of frames) {
      if (f.clock < src.when) continue;
      into.push([src.cue + src.offset + (f.clock - src.when), f.weights, f.time]);
      n++;
    }
    check(n >= 2, `${name}: ${n} frames drawn while the sound played`);
  }

  await page.evaluate(() => (window.pressPlay = () => document.getElementById('play').click()));
  const pressPlay = () => page.evaluate(() => window.pressPlay());
  const playFrom0 = pressPlay;
  await stretch('play from 0', playFrom0, 1.3);
  // Paused: nothing sounds (the beeps are 0.5 s apart: one would come within the 0.8 s waited).
  await page.evaluate(() => (window.onsets.length = 0));
  await page.waitForTimeout(800);
  await settle();
  const during = await page.evaluate(() => window.onsets.length);
  check(during === 0, `paused: no beep comes out (${during})`);
  await stretch('pause, then play', pressPlay, 1.1);
  // The scrub bar, while playing: back to 1.43 s, into the sound (offset 0.93 s); an input event
  // on it, as dragging gives.
  await stretch('scrub back to 1.43 s while playing', () => page.evaluate(() => {
    window.pressPlay();
    const s = document.getElementById('scrub');
    s.value = '1.43';
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }), 1.1);
  // A second back with the keyboard (←), paused, then played: the sound resumes in step.
  await stretch('← then play', async () => {
    await page.click('header b');
    await page.keyboard.press('ArrowLeft');
    await pressPlay();
  }, 1.1);
  // A live command (as a director sends on the WebSocket) starts the action with its sound, on a
  // script without sounds: `at +0.3` from time 0, so the sound's cue is 0.3 s.
  const liveSamples = [];
  await page.evaluate(() => {
    document.getElementById('script').value = 'group lips alpha 0\nend 20\n';
    window.studio.apply();
  });
  await stretch('a live command with its sound', () => page.evaluate(() => {
    window.pressPlay();
    const r = window.studio.live('at +0.3 start Say in lips sound beeps.wav');
    if (!r.ok) throw new Error(r.diagnostics.map((d) => d.text).join('; '));
  }), 1.3, { at: 0.3, into: liveSamples });
  check(beepsChecked >= 9, `${beepsChecked} beeps checked in all`);
  const liveScript = path.join(o.tmp, 'live.script'); // what the live command amounts to
  fs.writeFileSync(liveScript, 'group lips alpha 0\nat 0.3 start Say in lips\nend 20\n');

  // The weights of every frame against native `iface weights --at` at the sound's position.
  let worst = 0, worstTime = 0, mouthMoving = 0, frames = 0;
  for (const [set, script] of [[samples, scriptFile], [liveSamples, liveScript]]) {
    set.sort((a, b) => a[0] - b[0]);
    const times = set.map((s) => s[0]);
    const native = iface(o, ['weights', rigFile, ...animFiles, '--script', script, '--csv', '--at', times.join(',')]).trim().split('\n');
    const names = native[0].split(',').slice(1);
    const rows = native.slice(1).map((l) => l.split(',').map(Number));
    if (rows.length !== set.length) fail(`native gave ${rows.length} rows for ${set.length} times`);
    const mouth = names.map((n, j) => (n.startsWith('mouth') ? j : -1)).filter((j) => j >= 0);
    if (!mouth.length) fail(`no mouth expression among ${names.join(' ')}`);
    set.forEach(([t, w, shown], i) => {
      w.forEach((x, j) => (worst = Math.max(worst, Math.abs(x - rows[i][j + 1]))));
      worstTime = Math.max(worstTime, Math.abs(shown - t));
      if (mouth.some((j) => Math.abs(w[j]) > 0.05)) mouthMoving++;
    });
    frames += set.length;
  }
  check(frames >= 14 && mouthMoving >= 5, `the mouth moves in ${mouthMoving} of ${frames} frames`);
  check(worst <= 1e-6, `the face at each frame equals native iface weights at the sound's position (${frames} frames, worst ${worst.toExponential(2)}; scene vs sound time ${worstTime.toExponential(2)} s)`);
  console.log(`measured: worst beep onset against the animation ${(worstSync * 1000).toFixed(2)} ms (tolerance ${(kFrame * 1000).toFixed(1)} ms)`);
  check(errors.length === 0, `no console error on the way (${errors.join('; ')})`);

  // A suspended context (what a browser gives a page before any user gesture; headless Chromium
  // builds differ in their default, so the test suspends it itself): the page plays on
  // performance.now() without sound; the next click wakes the context and the scene moves onto
  // its clock with the sound scheduled from where the scene is.
  await page.evaluate(() => {
    document.getElementById('script').value = `group lips alpha 0\nat ${0.5} start Say in lips sound beeps.wav\nend 10\n`;
    window.studio.apply();
    if (!window.studio.playing) window.pressPlay();
  });
  await page.evaluate(() => window.studio.audio.ctx.suspend());
  await page.waitForFunction(() => window.studio.audio.clock === 'performance', null, { timeout: 10000 });
  const t1 = await page.evaluate(() => window.studio.anim.time);
  await page.waitForTimeout(500);
  const suspended = await page.evaluate(() => ({ state: window.studio.audio.ctx.state, n: window.studio.audio.sources.length, t: window.studio.anim.time }));
  check(suspended.state === 'suspended' && suspended.n === 0 && suspended.t > t1,
    `suspended: the scene goes on (${t1.toFixed(2)} -> ${suspended.t.toFixed(2)} s) on performance.now(), no sound scheduled`);
  await page.click('header b'); // a user gesture
  await page.waitForFunction(() => window.studio.audio.clock === 'audio' && window.studio.audio.sources.length === 1, null, { timeout: 10000 });
  const woken = await page.evaluate(() => ({ src: window.studio.audio.sources[0], state: window.studio.audio.ctx.state }));
  check(woken.state === 'running' && woken.src.cue === cue && Math.abs(woken.src.scene - (woken.src.cue + woken.src.offset)) <= kFrame,
    `a click wakes it: on the context's clock, the sound scheduled at scene ${woken.src.scene.toFixed(3)} s, ${woken.src.offset.toFixed(3)} s into it`);
  check(errors.length === 0, `no console error on the way (${errors.join('; ')})`);
} catch (e) {
  fail(`${e.stack || e}\n${errors.join('\n')}`);
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
  fs.rmSync(o.tmp, { recursive: true, force: true });
}
