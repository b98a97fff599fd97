// A lost connection, and replies out of order, in Debian's Chromium: the page reaches `mobimo kb serve` through two TCP
// relays (HTTP and WebSocket) that the test cuts, as a dropped network does. The banner shows, a
// key pressed meanwhile changes nothing, another client's command and a knowledge-base write made
// during the outage are on screen after the reconnect, and the goal is finished from where the
// menu stood (seed S1 in its minimal 3 commands: one before, one from the other client during
// the outage, one after). Before the cut, a command from the server API (the BCI decoder's
// path) reaches the screen by the server's push alone, and a menu reply held back until after a
// command's reply (the race that made web_assistant_screen flaky) does not undo the command.
import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { check, http, launchChromium, loadPlaywright, parseArgs, skip, startRelay, startServer } from './harness.mjs';

const args = parseArgs(process.argv);
if (!existsSync('web/node_modules/playwright-core')) skip('web/node_modules missing (run ./mobimo.sh setup)');
if (!existsSync(join(args.web, 'index.html'))) throw new Error(`${args.web}/index.html missing: the build did not bundle web/`);
const token = 'web-test-token';
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);
const server = await startServer({ mobimo: args.mobimo, web: args.web, problem: 'scenes/assist/domestic-s1.pddl', token });
const httpRelay = await startRelay(server.port);
const wsRelay = await startRelay(server.ws_port);
const menu = async () => (await http(server.port, 'GET', '/menu')).json;
const highlighted = (page) => page.$$eval('[data-menu-item]', (items) => {
  const i = items.findIndex((li) => li.getAttribute('aria-selected') === 'true');
  return { index: i, label: i >= 0 ? items[i].querySelector('.label').textContent : null };
});

let failed = null;
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  // the page learns the WebSocket port from GET /: point it at the relay
  await page.route((url) => url.pathname === '/', async (route) => {
    if (route.request().resourceType() !== 'fetch') return route.continue();
    try {
      const response = await route.fetch();
      const info = await response.json();
      return route.fulfill({ response, json: { ...info, websocket_port: wsRelay.port } });
    } catch {
      return route.abort('internetdisconnected');
    }
  });
  // a GET /menu reply that is held back until released: the reply to a fetch made before a
  // command, delivered after the command's own reply (the race behind the flaky assistant test)
  let hold = null;
  await page.route((url) => url.pathname === '/menu', async (route) => {
    if (route.request().method() !== 'GET' || !hold) return route.continue();
    const gate = hold;
    const response = await route.fetch();  // the menu as it is now
    gate.fetched();
    await gate.released;
    return route.fulfill({ response });
  });
  await page.goto(`http://127.0.0.1:${httpRelay.port}/#token=${token}`);
  await page.waitForSelector('[data-menu-item]');
  await page.waitForFunction(() => window.mobimo.links.changes && document.getElementById('banner').hidden, null, { timeout: 20000 });
  check(await page.isHidden('#banner'), 'connected: no banner');

  // an older menu view arriving after a newer one does not replace it
  {
    const gate = {};
    gate.fetchedOnce = new Promise((resolve) => { gate.fetched = resolve; });
    gate.released = new Promise((resolve) => { gate.release = resolve; });
    hold = gate;
    await page.evaluate(() => { window.heldRefresh = window.mobimo.refreshMenu(); });
    await gate.fetchedOnce;  // the server answered the GET with cursor 0; the page has not seen it
    hold = null;
    await page.keyboard.press('ArrowDown');
    await page.evaluate(() => window.mobimo.state.pending);
    gate.release();
    await page.evaluate(() => window.heldRefresh);
    const server = await menu();
    check(server.cursor === 1 && (await highlighted(page)).index === 1,
      'a menu reply older than the shown one (held back past a command) does not replace it');
    await page.keyboard.press('ArrowUp');
    await page.evaluate(() => window.mobimo.state.pending);
    check((await menu()).cursor === 0 && (await highlighted(page)).index === 0, 'ArrowUp: back at the first entry');
  }

  // the server API's command (as the BCI decoder sends it) reaches the screen by the push alone
  const pushed = await http(server.port, 'POST', '/menu/command', { token, body: { command: 'down' } });
  await page.waitForFunction((c) => document.querySelectorAll('[data-menu-item]')[c]?.getAttribute('aria-selected') === 'true',
    pushed.json.cursor, { timeout: 5000 });
  check(true, `a command from the server API moved the highlight to entry ${pushed.json.cursor}`);
  await http(server.port, 'POST', '/menu/command', { token, body: { command: 'up' } });
  await page.waitForFunction(() => document.querySelector('[data-menu-item]')?.getAttribute('aria-selected') === 'true', null, { timeout: 5000 });

  // S1, command 1 of 3 on the keyboard: select 'move'
  check((await highlighted(page)).label === 'move', "'move' is highlighted");
  await page.keyboard.press('Enter');
  await page.evaluate(() => window.mobimo.state.pending);
  const before = await menu();
  check(JSON.stringify(before.path) === JSON.stringify(['move']), `the menu refines 'move' (path ${JSON.stringify(before.path)})`);
  await page.waitForFunction(() => window.mobimo.view3d && window.mobimo.view3d.objectPosition('g2'), null, { timeout: 20000 });
  const g2Before = await page.evaluate(() => window.mobimo.view3d.objectPosition('g2'));

  // the line is cut
  httpRelay.cut();
  wsRelay.cut();
  await page.waitForSelector('#banner:not([hidden])', { timeout: 10000 });
  check(true, 'the banner shows the lost connection');
  await page.keyboard.press('ArrowDown');
  await page.evaluate(() => window.mobimo.state.pending);
  check((await menu()).cursor === before.cursor, 'a key pressed while disconnected changes nothing on the server');
  check(await page.isVisible('#banner'), 'the banner stays while the command fails');
  // command 2 of 3 comes from the other client during the outage; the knowledge base changes too
  const moved = (await http(server.port, 'POST', '/menu/command', { token, body: { command: 'down' } })).json;
  const write = await http(server.port, 'PATCH', '/objects/g2', { token, body: { attributes: { position: 'couch-table' } } });
  check(write.status === 200, `meanwhile another client moves the cursor to ${moved.cursor} and writes revision ${write.json.revision}`);
  await page.waitForTimeout(600);  // a few reconnect attempts fail
  check(await page.isVisible('#banner'), 'the banner stays while the server is unreachable');

  // the line is back
  httpRelay.restore();
  wsRelay.restore();
  await page.waitForSelector('#banner', { state: 'hidden', timeout: 15000 });
  check(true, 'the page reconnected and hid the banner');
  await page.waitForFunction((r) => window.mobimo.state.view && window.mobimo.state.view.kb_revision >= r, write.json.revision, { timeout: 10000 });
  const now = await menu();
  const labels = await page.$$eval('[data-menu-item]', (items) => items.map((li) => li.querySelector('.label').textContent));
  check(JSON.stringify(labels) === JSON.stringify(now.entries.map((e) => e.label)), 'the entries on screen are the server\'s');
  check((await highlighted(page)).index === now.cursor && now.cursor === moved.cursor,
    `the highlight is the other client's command (entry ${now.cursor}), not lost`);
  check((await page.textContent('[data-goal-reference]')).includes('move'), "the goal reference still shows 'move'");
  check((await page.textContent('#menu-status')).includes(String(write.json.revision)), `the screen shows revision ${write.json.revision}`);
  await page.waitForFunction((b) => {
    const p = window.mobimo.view3d.objectPosition('g2');
    return p && Math.hypot(p[0] - b[0], p[1] - b[1]) > 0.5;
  }, g2Before, { timeout: 10000 });
  check(true, 'the write made during the outage moved g2 in the 3-D view');

  // command 3 of 3 on the keyboard finishes S1 from where the menu stood
  check((await highlighted(page)).label === 'garden', "'garden' is highlighted");
  await page.keyboard.press('Enter');
  await page.evaluate(() => window.mobimo.state.pending);
  const done = await menu();
  check(done.fully_specified && done.goal.includes('garden'), `S1 is fully specified after 3 commands: ${done.goal}`);
  check(errors.length === 0, `no page errors (${errors.join('; ')})`);
  await page.close();
} catch (error) {
  failed = error;
} finally {
  await browser.close();
  await httpRelay.close();
  await wsRelay.close();
  await server.stop();
}
if (failed) {
  console.error(failed.stack || String(failed));
  process.exit(1);
}
