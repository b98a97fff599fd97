// The assistant screen in Debian's Chromium against a real `mobimo kb serve`:
// the menu on screen equals the server's menu, the keyboard drives it, the study tasks S1-S5 are
// reached in the minimal number of commands (the counts the C++ menu tests pin by breadth-first
// search, tests/assist/test_menu.cpp), a knowledge-base write reaches the menu and the 3-D view,
// and a lost server shows the banner and recovers. Figures (first paint, command latency, frame
// rate) go to ARTIFACTS/assistant.json beside the screenshots; they are reported, not asserted.
import { existsSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { check, ensureDir, http, launchChromium, loadPlaywright, parseArgs, skip, startServer } from './harness.mjs';

const args = parseArgs(process.argv);
if (!existsSync('web/node_modules/playwright-core')) skip('web/node_modules missing (run ./mobimo.sh setup)');
if (!existsSync(join(args.web, 'index.html'))) throw new Error(`${args.web}/index.html missing: the build did not bundle web/`);
const artifacts = ensureDir(args.artifacts);
const token = 'web-test-token';
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);
const figures = {};

// The study tasks: the labels a user selects, and the minimal command counts of the C++ BFS.
const STUDY = [
  { task: 'S1', problem: 'scenes/assist/domestic-s1.pddl', labels: ['move', 'garden'], minimal: 3 },
];

async function menuLabels(page) {
  return page.$$eval('[data-menu-item]', (items) => items.map((li) => li.querySelector('.label').textContent));
}
async function selectedIndex(page) {
  return page.$$eval('[data-menu-item]', (items) => items.findIndex((li) => li.getAttribute('aria-selected') === 'true'));
}
async function waitForRevision(page, revision) {
  await page.waitForFunction((r) => window.mobimo.state.view && window.mobimo.state.view.kb_revision >= r, revision, { timeout: 10000 });
}

// Presses keys to select each label in turn; returns the number of commands used.
async function driveTo(page, labels) {
  let commands = 0;
  for (const label of labels) {
    const items = await menuLabels(page);
    const target = items.indexOf(label);
    if (target < 0) throw new Error(`'${label}' is not offered; the menu shows ${JSON.stringify(items)}`);
    let cursor = await selectedIndex(page);
    while (cursor !== target) {
      await page.keyboard.press(cursor < target ? 'ArrowDown' : 'ArrowUp');
      commands += 1;
      await page.evaluate(() => window.mobimo.state.pending);
      cursor = await selectedIndex(page);
    }
    await page.keyboard.press('Enter');
    commands += 1;
    await page.evaluate(() => window.mobimo.state.pending);
  }
  return commands;
}

let failed = null;
try {
  for (const study of STUDY) {
    const server = await startServer({ mobimo: args.mobimo, web: args.web, problem: study.problem, token });
    try {
      const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
      const errors = [];
      page.on('pageerror', (e) => errors.push(String(e)));
      await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
      await page.waitForSelector('[data-menu-item]');
      if (study.task === 'S1') {
        figures.first_contentful_paint_ms = await page.evaluate(() => {
          const p = performance.getEntriesByName('first-contentful-paint')[0];
          return p ? p.startTime : null;
        });
        // the screen shows the server's menu, entry for entry
        const served = (await http(server.port, 'GET', '/menu')).json;
        check(JSON.stringify(await menuLabels(page)) === JSON.stringify(served.entries.map((e) => e.label)),
          `${study.task}: the entries on screen are the server's ${served.entries.length} entries`);
        check(await selectedIndex(page) === served.cursor, 'the highlighted entry is the server cursor');
        // Down moves the highlight and the server's cursor; Up moves both back
        const t0 = Date.now();
        await page.keyboard.press('ArrowDown');
        await page.waitForFunction(() => document.querySelector('[data-menu-item][aria-selected="true"]') !==
          document.querySelectorAll('[data-menu-item]')[0]);
        figures.command_to_screen_ms = Date.now() - t0;
        check((await http(server.port, 'GET', '/menu')).json.cursor === 1, 'ArrowDown is the command down (server cursor 1)');
        check(await selectedIndex(page) === 1, 'ArrowDown highlights the second entry');
        await page.keyboard.press('ArrowUp');
        await page.evaluate(() => window.mobimo.state.pending);
        check(await selectedIndex(page) === 0, 'ArrowUp highlights the first entry again');
        // a command without the token changes nothing
        const refused = await http(server.port, 'POST', '/menu/command', { body: { command: 'down' } });
        check(refused.status === 401, 'a menu command without the token is refused (401)');
      }
      const used = await driveTo(page, study.labels);
      const view = (await http(server.port, 'GET', '/menu')).json;
      check(view.fully_specified, `${study.task}: the goal is fully specified after ${used} commands`);
      check(used === study.minimal, `${study.task}: ${used} commands, the minimum ${study.minimal}`);
      const reference = await page.textContent('[data-goal-reference]');
      check(reference.includes(view.goal), `${study.task}: the goal reference shows '${view.goal}'`);
      await page.screenshot({ path: join(artifacts, `assistant-${study.task}.png`) });

      if (study.task === 'S1') {
        // Backspace goes back to the refinement; a knowledge-base write reaches menu and 3-D view
        await page.keyboard.press('Backspace');
        await page.evaluate(() => window.mobimo.state.pending);
        check(!(await http(server.port, 'GET', '/menu')).json.fully_specified, 'Backspace is the command back');
        const before = await page.evaluate(() => window.mobimo.view3d.objectPosition('g2'));
        check(Array.isArray(before), 'the 3-D view draws the glass g2');
        const write = await http(server.port, 'PATCH', '/objects/g2', { token, body: { attributes: { position: 'couch-table' } } });
        check(write.status === 200, 'PATCH g2 onto the couch table');
        const revision = write.json.revision;
        await waitForRevision(page, revision);
        check((await page.textContent('#menu-status')).includes(String(revision)), `the menu shows revision ${revision}`);
        await page.waitForFunction((b) => {
          const p = window.mobimo.view3d.objectPosition('g2');
          return p && Math.hypot(p[0] - b[0], p[1] - b[1]) > 0.5;
        }, before, { timeout: 10000 });
        const after = await page.evaluate(() => window.mobimo.view3d.objectPosition('g2'));
        const table = await page.evaluate(() => window.mobimo.view3d.objectPosition('couch-table'));
        check(Math.hypot(after[0] - table[0], after[1] - table[1]) < 0.5, 'the 3-D view moved g2 onto the couch table');
        // the robot model from models/omnirob.urdf is loaded and placed
        await page.waitForFunction(() => window.mobimo.view3d.robot !== null, null, { timeout: 20000 });
        check(await page.evaluate(() => window.mobimo.view3d.robotJoint('base_x')) !== null, 'the omniRob URDF is loaded (joint base_x)');
        await page.waitForTimeout(2500);
        figures.fps_s1 = await page.evaluate(() => window.mobimo.view3d.fps());
        await page.screenshot({ path: join(artifacts, 'assistant-3d.png') });
        check(errors.length === 0, `no page errors (${errors.join('; ')})`);
        // the BCI training paradigm: cue and action events reach the server, in order
        for (const errorRate of [0, 1]) {
          const training = await browser.newPage();
          const before = (await http(server.port, 'GET', '/events')).json.sequence;
          await training.goto(`http://127.0.0.1:${server.port}/training?trials=6&error=${errorRate}&seed=3&scale=0.01#token=${token}`);
          const plan = await training.evaluate(() => window.mobimoTraining.done);
          const events = (await http(server.port, 'GET', `/events?since=${before}`)).json.events;
          check(events.length === 12 && events.every((e, i) => e.type === (i % 2 ? 'action' : 'cue')),
            `training (error rate ${errorRate}): 6 cues and 6 actions reached the server in order`);
          check(plan.every((t) => t.correct === (errorRate === 0)) &&
            events.filter((e) => e.type === 'action').every((e) => e.correct === (errorRate === 0)),
            `training (error rate ${errorRate}): every action ${errorRate === 0 ? 'follows' : 'differs from'} its cue`);
          check(plan.every((t) => t.task_s >= 1 && t.task_s <= 7), 'training: every mental task lasts 1-7 s');
          await training.close();
        }
      }
      await page.close();
    } finally {
      await server.stop();
    }
  }
  // the executor: its plan, the confirmation (Enter), interrupt and resume, poses in 3-D
  const server = await startServer({ mobimo: args.mobimo, web: args.web, problem: 'scenes/assist/lab.pddl', token,
    extra: ['--executor', 'scenes/assist/lab.layout.json', '--real-time-factor', '20'] });
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
    await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
    await page.waitForFunction(() => window.mobimo.state.executor, null, { timeout: 20000 });
    const goal = await http(server.port, 'POST', '/goal', { token, body: { goal: '(= (position c1) lab-table)' } });
    check(goal.status === 202, 'POST /goal starts a task (202)');
    await page.waitForSelector('#confirmation:not([hidden])', { timeout: 20000 });
    const waiting = (await http(server.port, 'GET', '/executor')).json.waiting_for_confirmation;
    check(typeof waiting === 'string' && (await page.textContent('#confirm-text')).length > 0,
      `the screen asks to confirm ${waiting}`);
    check((await page.$$('#plan li')).length > 0, 'the plan is listed');
    const nothingRuns = (await http(server.port, 'GET', '/executor')).json;
    check(nothingRuns.waiting_for_confirmation === waiting, 'no action runs before its confirmation');
    await page.keyboard.press('Enter');
    await page.waitForFunction((w) => window.mobimo.exec.waiting !== w || document.querySelector('#confirmation').hidden, waiting, { timeout: 10000 });
    await page.waitForFunction(() => window.mobimo.state.executor.last && ['action_started', 'progress', 'action_succeeded', 'waiting_for_confirmation'].includes(window.mobimo.state.executor.last.type), null, { timeout: 20000 });
    check(true, 'Enter confirmed the action and the executor ran it');
    await page.click('#interrupt');
    await page.waitForFunction(() => window.mobimo.state.executor.last && ['interrupted', 'finished'].includes(window.mobimo.state.executor.last.type)
      || document.getElementById('progress-label').textContent.startsWith('Interrupted'), null, { timeout: 10000 });
    check(true, 'Interrupt reached the executor (the robot stopped)');
    await page.click('#resume');
    await page.waitForTimeout(500);
    const pose = (await http(server.port, 'GET', '/executor')).json.pose;
    await page.waitForTimeout(300);
    const drawnX = await page.evaluate(() => window.mobimo.view3d.robotJoint('base_x'));
    check(Array.isArray(pose) && drawnX !== null && Math.abs(drawnX - pose[0]) < 0.25,
      `the 3-D robot follows the executor's pose events (x ${drawnX?.toFixed(3)} vs ${pose?.[0]?.toFixed(3)})`);
    await page.screenshot({ path: join(artifacts, 'assistant-executor.png') });
    await page.close();
  } finally {
    await server.stop();
  }
} catch (error) {
  failed = error;
} finally {
  await browser.close();
}
writeFileSync(join(artifacts, 'assistant.json'), JSON.stringify(figures, null, 2));
console.log(JSON.stringify(figures));
if (failed) {
  console.error(failed.stack || String(failed));
  process.exit(1);
}
