// Test harness for the browser front end: a knowledge-base server of our own (mobimo kb serve on a
// free port, fresh database), Debian's Chromium through playwright-core, and small assertions.
// Exit code 77 tells CTest the test was skipped (a missing tool), anything else non-zero failed.
import { spawn } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const SKIP = 77;

export function parseArgs(argv) {
  const args = {};
  for (let i = 2; i < argv.length; i += 2) args[argv[i].replace(/^--/, '')] = argv[i + 1];
  return args;
}

export function skip(reason) {
  console.log(`SKIPPED: ${reason}`);
  process.exit(SKIP);
}

export function check(condition, message) {
  if (!condition) throw new Error(`check failed: ${message}`);
  console.log(`ok - ${message}`);
}

export const CHROMIUM = process.env.MOBIMO_CHROMIUM || '/usr/bin/chromium';

export async function loadPlaywright() {
  try {
    return await import('playwright-core');
  } catch {
    return skip('playwright-core is not installed (run ./mobimo.sh setup: npm ci in web/)');
  }
}

export async function launchChromium(playwright) {
  if (!existsSync(CHROMIUM)) skip(`${CHROMIUM} missing (run ./mobimo.sh setup: Debian chromium)`);
  return playwright.chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    // The machine has no network and no GPU: no background connections, WebGL on SwiftShader.
    args: ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
  });
}

/** Starts `mobimo kb serve` on free ports with a fresh database; resolves to {port, ws_port, stop}. */
export async function startServer({ mobimo, web, problem, token, extra = [] }) {
  const dir = mkdtempSync(join(tmpdir(), 'mobimo-web-'));
  const child = spawn(mobimo, ['kb', 'serve', '--db', join(dir, 'kb.sqlite'), '--port', '0',
    '--token', token, '--problem', problem, '--web', web, '--json', ...extra], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const ready = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`kb serve did not start: ${stderr}`)), 30000);
    child.stdout.on('data', (d) => {
      out += d;
      try { const j = JSON.parse(out); clearTimeout(timer); resolve(j); } catch { /* incomplete */ }
    });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`kb serve exited ${code}: ${stderr}`)); });
  });
  return {
    ...ready,
    stderr: () => stderr,
    stop: async () => {
      const exited = new Promise((resolve) => child.once('exit', resolve));
      child.kill('SIGTERM');
      await exited;
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

export function ensureDir(dir) { mkdirSync(dir, { recursive: true }); return dir; }

export async function http(port, method, path, { token, body } = {}) {
  const headers = { Accept: 'application/json' };
  if (token) headers.Authorization = `Bearer ${token}`;
  if (body !== undefined) headers['Content-Type'] = 'application/json';
  const r = await fetch(`http://127.0.0.1:${port}${path}`, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
  const text = await r.text();
  return { status: r.status, json: text ? JSON.parse(text) : null };
}

/**
 * A TCP relay in front of `target` (127.0.0.1:PORT) that can cut the line: `cut()` drops every
 * relayed connection and refuses new ones (connections are accepted and closed at once, as a
 * lost network looks to a browser), `restore()` relays again. The port stays the same.
 */
export async function startRelay(targetPort) {
  const net = await import('node:net');
  const live = new Set();
  let cut = false;
  const server = net.createServer((client) => {
    if (cut) { client.destroy(); return; }
    const upstream = net.connect(targetPort, '127.0.0.1');
    const pair = { client, upstream };
    live.add(pair);
    const drop = () => { client.destroy(); upstream.destroy(); live.delete(pair); };
    client.on('error', drop).on('close', drop);
    upstream.on('error', drop).on('close', drop);
    client.pipe(upstream);
    upstream.pipe(client);
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  return {
    port: server.address().port,
    cut() {
      cut = true;
      for (const { client, upstream } of live) { client.destroy(); upstream.destroy(); }
      live.clear();
    },
    restore() { cut = false; },
    close: () => new Promise((resolve) => { for (const p of live) { p.client.destroy(); p.upstream.destroy(); } server.close(resolve); }),
  };
}

/** Starts `mobimo view ARGS` on a free port; resolves to {port, stop}. */
export async function startViewer(mobimo, web, viewArgs) {
  const child = spawn(mobimo, ['view', ...viewArgs, '--port', '0', '--web', web], { stdio: ['ignore', 'ignore', 'pipe'] });
  const port = await new Promise((resolve, reject) => {
    let err = '';
    const timer = setTimeout(() => reject(new Error(`mobimo view did not start: ${err}`)), 60000);
    child.stderr.on('data', (d) => {
      err += d;
      const m = /http:\/\/[^:]+:(\d+)\//.exec(err);
      if (m) { clearTimeout(timer); resolve(Number(m[1])); }
    });
    child.on('exit', (code) => { clearTimeout(timer); reject(new Error(`mobimo view exited ${code}: ${err}`)); });
  });
  return { port, stop: () => child.kill('SIGTERM') };
}
