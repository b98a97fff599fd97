// The front end's figures in headless Chromium (docs/web.md, "Measured"): one JSON object on
// stdout, progress on stderr.
//
//   node web/bench/bench.mjs --mobimo build/bin/mobimo --web build/web [--samples 30] [--seconds 3]
//     [--loads 5] [--parts paint,latency,fps]
//
// - bundle: every file the pages load, raw and gzipped; what the assistant screen needs before
//   its menu (the entry and its static imports) and what it loads after (the 3-D view).
// - first paint: a fresh browser context (empty cache) per load of the assistant screen from a
//   local `kb serve`: first contentful paint, the menu on screen (the page's own
//   performance mark), the 3-D view's first frame.
// - latency: key press -> DOM (the highlighted entry changes) and -> the next frame, and a
//   command posted to the server API (as the BCI decoder does) -> DOM, over `samples` commands.
// - frame rate: the omniRob and a generated 200-object household (and the S1 household) drawn
//   every animation frame, per rendering profile (antialias, pixel ratio, shadows, shared
//   materials), for `seconds` seconds; plus the draw time of one frame with the GPU's work
//   (a one-pixel read waits for it), whose inverse is the frame rate the machine can sustain.
// - cpu_ms_per_frame: the CPU time all of Chromium's processes used per frame drawn in that
//   window (/proc); fps_at_one_core = 1000 / it is the frame rate one otherwise idle core gives,
//   a figure the machine's load does not change much (wall-clock figures it does).
// The machine's load average is reported before and after: the figures depend on it.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync } from 'node:fs';
import { cpus, loadavg, tmpdir } from 'node:os';
import { join } from 'node:path';
import { gzipSync } from 'node:zlib';
import { http, launchChromium, loadPlaywright, parseArgs, startServer } from '../tests/harness.mjs';

const args = { samples: '30', seconds: '3', loads: '5', parts: 'paint,latency,fps', ...parseArgs(process.argv) };
const parts = new Set(args.parts.split(','));
const samples = Number(args.samples);
const seconds = Number(args.seconds);
const token = 'bench-token';
const log = (...m) => console.error('bench:', ...m);
const stats = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const q = (p) => s[Math.min(s.length - 1, Math.floor(p * s.length))];
  const r = (v) => Math.round(v * 10) / 10;
  return { n: s.length, p50: r(q(0.5)), p95: r(q(0.95)), max: r(s[s.length - 1]), mean: r(s.reduce((a, b) => a + b, 0) / s.length) };
};

function bundle(web) {
  const dir = join(web, 'web');
  const files = {};
  for (const f of readdirSync(dir)) {
    const data = readFileSync(join(dir, f));
    files[f] = { bytes: data.length, gzip_bytes: gzipSync(data, { level: 9 }).length };
  }
  for (const f of ['index.html', 'viewer.html', 'training.html']) {
    const data = readFileSync(join(web, f));
    files[f] = { bytes: data.length, gzip_bytes: gzipSync(data, { level: 9 }).length };
  }
  // the assistant's entry and the chunks it imports statically come before the menu
  const statics = (entry) => [...readFileSync(join(dir, entry), 'utf8').matchAll(/from"\.\/(chunk-[^"]+\.js)"/g)].map((m) => m[1]);
  const before = ['index.html', 'style.css', 'assistant.js', ...statics('assistant.js')];
  const sum = (names) => names.reduce((a, n) => a + files[n].gzip_bytes, 0);
  return {
    files,
    total_gzip_bytes: sum(Object.keys(files)),
    assistant_before_menu_gzip_bytes: sum(before),
    assistant_total_gzip_bytes: sum(Object.keys(files).filter((n) => !/viewer|training/.test(n))),
  };
}

async function firstPaint(browser, server) {
  const fcp = [];
  const menu = [];
  const view3d = [];
  for (let k = 0; k < Number(args.loads); ++k) {
    const context = await browser.newContext({ viewport: { width: 1600, height: 900 } });
    const page = await context.newPage();
    await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
    await page.waitForFunction(() => performance.getEntriesByName('mobimo:view3d').length > 0, null, { timeout: 60000 });
    const t = await page.evaluate(() => ({
      fcp: performance.getEntriesByName('first-contentful-paint')[0]?.startTime,
      menu: performance.getEntriesByName('mobimo:menu')[0]?.startTime,
      view3d: performance.getEntriesByName('mobimo:view3d')[0]?.startTime,
    }));
    fcp.push(t.fcp);
    menu.push(t.menu);
    view3d.push(t.view3d);
    await context.close();
  }
  return { first_contentful_paint_ms: stats(fcp), menu_on_screen_ms: stats(menu), view3d_first_frame_ms: stats(view3d) };
}

// The page notes when the highlighted entry changes (a MutationObserver) and the next animation
// frame after it; the key's own time is the event's timeStamp (same clock, performance.now()).
async function latency(browser, server) {
  const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
  await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
  await page.waitForSelector('[data-menu-item]');
  await page.waitForFunction(() => window.mobimo.links.changes && window.mobimo.view3d && window.mobimo.view3d.robot, null, { timeout: 60000 });
  await page.evaluate(() => {
    const probe = { key: null, changes: [] };
    window.addEventListener('keydown', (e) => { probe.key = e.timeStamp; }, true);
    let shown = -1;  // a re-render with the same highlight (the push of the page's own command) is no change
    new MutationObserver(() => {
      const at = performance.now();
      const now = [...document.querySelectorAll('[data-menu-item]')].findIndex((li) => li.getAttribute('aria-selected') === 'true');
      if (now === shown) return;
      shown = now;
      const change = { at, wall: performance.timeOrigin + at, frame: null, key: probe.key };
      probe.changes.push(change);
      requestAnimationFrame((frame) => { change.frame = frame; });
    }).observe(document.getElementById('menu'), { attributes: true, attributeFilter: ['aria-selected'], subtree: true });
    new MutationObserver(() => { probe.referenceAt = performance.now(); })
      .observe(document.getElementById('goal-reference'), { childList: true, characterData: true, subtree: true });
    window.benchProbe = probe;
  });
  const waitChange = async (n) => page.waitForFunction((k) => window.benchProbe.changes.length > k && window.benchProbe.changes[k].frame !== null, n, { timeout: 10000 });
  const keyDom = [];
  const keyFrame = [];
  for (let k = 0; k < samples; ++k) {
    const n = await page.evaluate(() => window.benchProbe.changes.length);
    await page.keyboard.press(k % 2 ? 'ArrowUp' : 'ArrowDown');
    await waitChange(n);
    await page.evaluate(() => window.mobimo.state.pending);
    const c = await page.evaluate((i) => window.benchProbe.changes[i], n);
    if (c.key === null || c.at < c.key) throw new Error(`latency probe: a change at ${c.at} before its key at ${c.key}`);
    keyDom.push(c.at - c.key);
    keyFrame.push(c.frame - c.key);
    await page.waitForTimeout(50);
  }
  // select and back change the list: no prediction, the server's reply is drawn
  const selectDom = [];
  const reference = () => page.textContent('[data-goal-reference]');
  for (let k = 0; k < Math.min(samples, 10); ++k) {
    for (const key of ['Enter', 'Backspace']) {
      const text = await reference();
      await page.keyboard.press(key);
      await page.waitForFunction((old) => document.querySelector('[data-goal-reference]').textContent !== old, text, { timeout: 10000 });
      const changedAt = await page.evaluate(() => window.benchProbe.referenceAt);
      selectDom.push(changedAt - (await page.evaluate(() => window.benchProbe.key)));
      await page.evaluate(() => window.mobimo.state.pending);
    }
  }
  const apiDom = [];
  for (let k = 0; k < samples; ++k) {
    const n = await page.evaluate(() => window.benchProbe.changes.length);
    const sent = performance.timeOrigin + performance.now();
    await http(server.port, 'POST', '/menu/command', { token, body: { command: k % 2 ? 'up' : 'down' } });
    await waitChange(n);
    const c = await page.evaluate((i) => window.benchProbe.changes[i], n);
    apiDom.push(c.wall - sent);
    await page.waitForTimeout(50);
  }
  const roundTrips = await page.evaluate(() => window.mobimo.state.commandTimes);
  await page.close();
  return {
    key_to_dom_ms: stats(keyDom),
    key_to_next_frame_ms: stats(keyFrame),
    select_back_key_to_dom_ms: stats(selectDom),
    command_round_trip_ms: stats(roundTrips),
    server_api_to_dom_ms: stats(apiDom),
  };
}

// CPU time [ms] used so far by this process's Chromium (every descendant process: browser,
// renderer, GPU process with SwiftShader), from /proc: what a frame costs whatever the load.
function chromiumCpuMs() {
  const parent = new Map();
  const ticks = new Map();
  for (const pid of readdirSync('/proc').filter((d) => /^\d+$/.test(d))) {
    try {
      const stat = readFileSync(`/proc/${pid}/stat`, 'utf8');
      const f = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
      parent.set(Number(pid), Number(f[1]));
      ticks.set(Number(pid), Number(f[11]) + Number(f[12]));  // utime + stime
    } catch { /* exited */ }
  }
  const isOurs = (pid) => { for (let p = pid, k = 0; p > 1 && k < 20; p = parent.get(p) ?? 0, ++k) if (p === process.pid) return true; return false; };
  let total = 0;
  for (const [pid, t] of ticks) if (pid !== process.pid && isOurs(pid)) total += t;
  return (total * 1000) / 100;  // USER_HZ = 100 on Linux
}

async function frameRate(browser, server, profile) {
  // a HiDPI screen (device pixel ratio 2): the profile's pixel ratio decides what is drawn
  const page = await browser.newPage({ viewport: { width: 1600, height: 900 }, deviceScaleFactor: 2 });
  await page.goto(`http://127.0.0.1:${server.port}/?render=continuous&${profile.query}#token=${token}`);
  await page.waitForFunction(() => window.mobimo.view3d && window.mobimo.view3d.robot && window.mobimo.view3d.objectCount() > 0, null, { timeout: 60000 });
  await page.waitForTimeout(1000);
  // count every frame drawn in the window (fps() keeps the last 2 s only)
  const cpu0 = chromiumCpuMs();
  const counted = await page.evaluate((ms) => new Promise((resolve) => {
    let n = 0;
    const t = performance.now();
    const tick = () => { n += 1; if (performance.now() - t < ms) requestAnimationFrame(tick); else resolve({ n, ms: performance.now() - t }); };
    requestAnimationFrame(tick);
  }), seconds * 1000);
  const cpuPerFrame = (chromiumCpuMs() - cpu0) / counted.n;
  const result = await page.evaluate(() => {
    const v = window.mobimo.view3d;
    const canvas = v.renderer.domElement;
    return { draw_calls: v.drawCalls(), objects: v.objectCount(), canvas: [canvas.width, canvas.height], frame_ms: v.timeFrames(20) };
  });
  await page.close();
  return {
    profile: profile.name,
    fps: Math.round((10 * (counted.n * 1000)) / counted.ms) / 10,
    frame_ms: Math.round(result.frame_ms * 10) / 10,
    capacity_fps: Math.round(10000 / result.frame_ms) / 10,
    cpu_ms_per_frame: Math.round(cpuPerFrame * 10) / 10,
    fps_at_one_core: Math.round(10000 / cpuPerFrame) / 10,
    draw_calls: result.draw_calls,
    objects: result.objects,
    canvas_px: result.canvas,
  };
}

const PROFILES = [
  { name: 'default (no antialias, pixel ratio 1, no shadows, shared materials)', query: '' },
  { name: 'antialias', query: 'aa=1' },
  { name: 'pixel ratio 2', query: 'pr=2' },
  { name: 'pixel ratio 0.5', query: 'pr=0.5' },
  { name: 'shadows', query: 'shadows=1' },
  { name: 'one material per visual', query: 'share=0' },
  { name: 'all on (antialias, ratio 2, shadows, a material per visual)', query: 'aa=1&pr=2&shadows=1&share=0' },
];

const out = { date: new Date().toISOString(), cpus: cpus().length, load_before: loadavg().map((v) => Math.round(v * 100) / 100) };
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);
out.chromium = browser.version();
out.bundle = bundle(args.web);
const work = mkdtempSync(join(tmpdir(), 'mobimo-web-bench-'));
try {
  const s1 = await startServer({ mobimo: args.mobimo, web: args.web, problem: 'scenes/assist/domestic-s1.pddl', token });
  try {
    if (parts.has('paint')) {
      log('first paint');
      out.first_paint = await firstPaint(browser, s1);
    }
    if (parts.has('latency')) {
      log('latency');
      out.latency = await latency(browser, s1);
    }
    if (parts.has('fps')) {
      log('frame rate, S1 household');
      out.frame_rate_s1 = await frameRate(browser, s1, PROFILES[0]);
    }
  } finally {
    await s1.stop();
  }
  if (parts.has('fps')) {
    const problem = join(work, 'domestic-200.pddl');
    execFileSync(args.mobimo, ['assist', 'generate', '--objects', '200', '--seed', '7', '--goal', 's1', '--out', problem]);
    const big = await startServer({ mobimo: args.mobimo, web: args.web, problem, token });
    try {
      out.frame_rate_200_objects = [];
      for (const profile of PROFILES) {
        log(`frame rate, 200 objects, ${profile.name}`);
        out.frame_rate_200_objects.push(await frameRate(browser, big, profile));
      }
    } finally {
      await big.stop();
    }
  }
} finally {
  await browser.close();
  rmSync(work, { recursive: true, force: true });
}
out.load_after = loadavg().map((v) => Math.round(v * 100) / 100);
console.log(JSON.stringify(out, null, 2));
