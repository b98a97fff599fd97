// The assistant screen in Debian's Chromium against a real `mobimo kb serve`:
// the menu on screen equals the server's menu, the keyboard drives it, the study tasks S1-S5 are
// reached in the minimal number of commands (the counts the C++ menu tests pin by breadth-first
// search, tests/assist/test_menu.cpp), a knowledge-base write reaches the menu and the 3-D view,
// the executor's confirmation, interrupt and resume, and a 200-object household drawn whole.
// Screenshots go to ARTIFACTS/. Figures (first paint, latency, frame rate, bundle size) are the
// benchmark's (web/bench/bench.mjs), not this test's. A lost connection: reconnect.test.mjs.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { check, ensureDir, http, launchChromium, loadPlaywright, parseArgs, skip, startServer } from './harness.mjs';

const args = parseArgs(process.argv);
if (!existsSync('web/node_modules/playwright-core')) skip('web/node_modules missing (run ./mobimo.sh setup)');
if (!existsSync(join(args.web, 'index.html'))) throw new Error(`${args.web}/index.html missing: the build did not bundle web/`);
const artifacts = ensureDir(args.artifacts);
const token = 'web-test-token';
const playwright = await loadPlaywright();
const browser = await launchChromium(playwright);

// The study tasks as key presses: 'up' / 'down' move the highlight (the menu wraps around), '=X'
// is Enter while the entry labelled X is highlighted. The routes are GoalMenu::shortestCommands
// on the knowledge base served from each task's problem file; their lengths are the minima an independent breadth-first search pins in
// tests/assist/test_menu.cpp (S1 3, S2 11, S3 9, S4 14, S5 13 + 12). S5 is two goals, as in the
// seed: fill the balloon glass with red wine, then (its effect written to the knowledge base) give
// it to the friend.
const STUDY = [
  { task: 'S1', problem: 'scenes/assist/domestic-s1.pddl', stages: [{ minimal: 3, keys: ['=move', 'down', '=garden'] }] },
  { task: 'S2', problem: 'scenes/assist/domestic-s2.pddl', stages: [{ minimal: 11, keys: [
    'up', '=drink', 'up', 'up', 'up', 'up', '=the glass with shape beer-mug', 'down', '=in-room living-room', 'down', '=beer'] }] },
  { task: 'S3', problem: 'scenes/assist/domestic-s3.pddl', stages: [{ minimal: 9, keys: [
    'up', 'up', 'up', 'up', '=arrange', 'down', '=the rose with position v2', 'down', '=position the table with (position b5 it)'] }] },
  { task: 'S4', problem: 'scenes/assist/domestic-s4.pddl', stages: [{ minimal: 14, keys: [
    'down', 'down', 'down', '=drop', 'down', 'down', 'down', '=rose', 'down', '=position the vase with (position r1 it)',
    'up', 'up', 'up', '=the table with (position b5 it)'] }] },
  { task: 'S5', problem: 'scenes/assist/domestic-s5.pddl', stages: [
    { minimal: 13, keys: ['up', 'up', '=pour', 'up', 'up', 'up', '=other', '=shape balloon', 'down', 'down', 'down', 'down', '=red-wine'],
      effect: { object: 'g2', attributes: { content: 'red-wine' } } },
    { minimal: 12, keys: ['down', 'down', 'down', 'down', '=give', 'down', 'down', '=glass', 'down', 'down',
      '=the glass with position shelf-right', '=in-room garden'] }] },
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

// Presses the keys of a route; checks the highlighted label before each Enter; returns the number
// of commands used.
async function driveKeys(page, task, keys) {
  let commands = 0;
  for (const key of keys) {
    if (key.startsWith('=')) {
      const items = await menuLabels(page);
      const highlighted = items[await selectedIndex(page)];
      if (highlighted !== key.slice(1)) {
        throw new Error(`${task}: '${key.slice(1)}' should be highlighted before Enter, the menu highlights '${highlighted}' of ${JSON.stringify(items)}`);
      }
      await page.keyboard.press('Enter');
    } else {
      await page.keyboard.press(key === 'up' ? 'ArrowUp' : 'ArrowDown');
    }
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
      // S1 checks the 3-D view; S2-S5 the menu alone (the 3-D module is most of a page load)
      await page.goto(`http://127.0.0.1:${server.port}/${study.task === 'S1' ? '' : '?view3d=0'}#token=${token}`);
      await page.waitForSelector('[data-menu-item]');
      if (study.task === 'S1') {
        // the screen shows the server's menu, entry for entry
        const served = (await http(server.port, 'GET', '/menu')).json;
        check(JSON.stringify(await menuLabels(page)) === JSON.stringify(served.entries.map((e) => e.label)),
          `${study.task}: the entries on screen are the server's ${served.entries.length} entries`);
        check(await selectedIndex(page) === served.cursor, 'the highlighted entry is the server cursor');
        // Down moves the highlight and the server's cursor; Up moves both back
        await page.keyboard.press('ArrowDown');
        await page.waitForFunction(() => document.querySelector('[data-menu-item][aria-selected="true"]') !==
          document.querySelectorAll('[data-menu-item]')[0]);
        check((await http(server.port, 'GET', '/menu')).json.cursor === 1, 'ArrowDown is the command down (server cursor 1)');
        check(await selectedIndex(page) === 1, 'ArrowDown highlights the second entry');
        await page.keyboard.press('ArrowUp');
        await page.evaluate(() => window.mobimo.state.pending);
        check(await selectedIndex(page) === 0, 'ArrowUp highlights the first entry again');
        // a command without the token changes nothing
        const refused = await http(server.port, 'POST', '/menu/command', { body: { command: 'down' } });
        check(refused.status === 401, 'a menu command without the token is refused (401)');
      }
      for (const [k, stage] of study.stages.entries()) {
        const name = study.stages.length > 1 ? `${study.task} goal ${k + 1}` : study.task;
        const used = await driveKeys(page, name, stage.keys);
        const view = (await http(server.port, 'GET', '/menu')).json;
        check(view.fully_specified, `${name}: the goal is fully specified after ${used} commands`);
        check(used === stage.minimal, `${name}: ${used} commands, the minimum ${stage.minimal}`);
        const reference = await page.textContent('[data-goal-reference]');
        check(reference.includes(view.goal), `${name}: the goal reference shows '${view.goal}'`);
        await page.screenshot({ path: join(artifacts, `assistant-${study.task}${study.stages.length > 1 ? `-${k + 1}` : ''}.png`) });
        if (stage.effect) {
          // the robot carried the goal out: its effect reaches the knowledge base, the menu follows
          const write = await http(server.port, 'PATCH', `/objects/${stage.effect.object}`, { token, body: { attributes: stage.effect.attributes } });
          check(write.status === 200, `${name}: its effect is written to the knowledge base`);
          await waitForRevision(page, write.json.revision);
          // back to the first entry of the top menu (not counted: the seed's GUI returns there after a
          // goal, as the BCI study does, src/bci/study.cpp)
          for (let guard = 0; guard < 20 && ((await http(server.port, 'GET', '/menu')).json.path || []).length > 0; ++guard) {
            await page.keyboard.press('Backspace');
            await page.evaluate(() => window.mobimo.state.pending);
          }
          for (let guard = 0; guard < 20 && (await http(server.port, 'GET', '/menu')).json.cursor !== 0; ++guard) {
            await page.keyboard.press('ArrowUp');
            await page.evaluate(() => window.mobimo.state.pending);
          }
          const top = (await http(server.port, 'GET', '/menu')).json;
          check((top.path || []).length === 0 && top.cursor === 0, `${name}: the menu is back at its first entry`);
        }
      }

      if (study.task === 'S1') {
        // Backspace goes back to the refinement; a knowledge-base write reaches menu and 3-D view
        await page.keyboard.press('Backspace');
        await page.evaluate(() => window.mobimo.state.pending);
        check(!(await http(server.port, 'GET', '/menu')).json.fully_specified, 'Backspace is the command back');
        await page.waitForFunction(() => window.mobimo.view3d && window.mobimo.view3d.objectPosition('g2'), null, { timeout: 20000 });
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
        await page.waitForFunction(() => window.mobimo.view3d && window.mobimo.view3d.robot !== null, null, { timeout: 20000 });
        check(await page.evaluate(() => window.mobimo.view3d.robotJoint('base_x')) !== null, 'the omniRob URDF is loaded (joint base_x)');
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
  // the 3-D view's frame rate with the omniRob and 200 objects (a generated domestic problem)
  {
    const dir = mkdtempSync(join(tmpdir(), 'mobimo-web-200-'));
    const problem = join(dir, 'domestic-200.pddl');
    execFileSync(args.mobimo, ['assist', 'generate', '--objects', '200', '--seed', '7', '--goal', 's1', '--out', problem]);
    const server = await startServer({ mobimo: args.mobimo, web: args.web, problem, token });
    try {
      const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
      await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
      await page.waitForFunction(() => window.mobimo.view3d && window.mobimo.view3d.robot !== null, null, { timeout: 20000 });
      // every object with a place is drawn; drinks, shapes, colours and rooms are not things
      const abstract = new Set(['robot', 'drink', 'shape', 'color', 'room']);
      const things = (await http(server.port, 'GET', '/objects')).json.objects.filter((o) => !abstract.has(o.type)).length;
      await page.waitForFunction((n) => window.mobimo.view3d.objectCount() >= n, things, { timeout: 20000 });
      check(things >= 200, `the 3-D view draws all ${things} things of the 200-object problem`);
      const sizes = new Set((await http(server.port, 'GET', '/objects')).json.objects.filter((o) => !abstract.has(o.type))
        .map((o) => (['table', 'shelf', 'flowerbed', 'person'].includes(o.type) ? o.type : 'item'))).size;
      const calls = await page.evaluate(() => window.mobimo.view3d.objectDrawCalls());
      check(calls === sizes, `the ${things} things take ${calls} draw calls, one per kind of box (instanced)`);
      await page.screenshot({ path: join(artifacts, 'assistant-200-objects.png') });
      await page.close();
    } finally {
      await server.stop();
      rmSync(dir, { recursive: true, force: true });
    }
  }
  // the executor: its plan, the confirmation (Enter), interrupt and resume, poses in 3-D
  const server = await startServer({ mobimo: args.mobimo, web: args.web, problem: 'scenes/assist/lab.pddl', token,
    extra: ['--executor', 'scenes/assist/lab.layout.json', '--real-time-factor', '20'] });
  try {
    const page = await browser.newPage({ viewport: { width: 1600, height: 900 } });
    await page.goto(`http://127.0.0.1:${server.port}/#token=${token}`);
    await page.waitForFunction(() => window.mobimo.state.executor, null, { timeout: 20000 });
    // the goal is chosen in the menu (the cup c1 onto the table); finishing it starts the task
    await page.waitForSelector('[data-menu-item]');
    const used = await driveKeys(page, 'executor goal', ['down', 'down', 'down', '=drop', 'down', 'down',
      '=the cup with position shelf-left', 'down', '=table']);
    const chosen = (await http(server.port, 'GET', '/menu')).json;
    check(chosen.fully_specified && chosen.goal_pddl.includes('(= (position c1) lab-table)'),
      `the menu formulated ${chosen.goal_pddl} in ${used} commands`);
    let started = null;
    for (let k = 0; k < 100 && !started; ++k) {
      const status = (await http(server.port, 'GET', '/executor')).json;
      if (status.goal === chosen.goal_pddl) started = status;
      else await page.waitForTimeout(100);
    }
    check(started !== null, 'finishing the goal in the menu started the executor on it');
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
    // the executor is paused (braked in motion, or held at its next confirmation) or already done
    let interrupted = false;
    for (let k = 0; k < 100 && !interrupted; ++k) {
      const state = (await http(server.port, 'GET', '/executor')).json;
      interrupted = state.paused === true || state.running === false;
      if (!interrupted) await page.waitForTimeout(100);
    }
    check(interrupted, 'Interrupt reached the executor (the robot stopped)');
    // the robot stands still now: the drawn base must come to the executor's pose (no fixed
    // wait: compare until they agree, or fail after 10 s)
    let pose = null;
    let drawn = null;
    for (let k = 0; k < 100; ++k) {
      pose = (await http(server.port, 'GET', '/executor')).json.pose;
      drawn = await page.evaluate(() => ['base_x', 'base_y'].map((j) => window.mobimo.view3d?.robotJoint(j) ?? null));
      if (Array.isArray(pose) && drawn[0] !== null && Math.hypot(drawn[0] - pose[0], drawn[1] - pose[1]) < 0.01) break;
      await page.waitForTimeout(100);
    }
    check(Array.isArray(pose) && drawn[0] !== null && Math.hypot(drawn[0] - pose[0], drawn[1] - pose[1]) < 0.01,
      `the 3-D robot stands at the executor's pose (${drawn.map((v) => v?.toFixed(3))} vs ${pose?.slice(0, 2).map((v) => v.toFixed(3))})`);
    await page.click('#resume');
    let resumed = false;
    for (let k = 0; k < 100 && !resumed; ++k) {
      const status = (await http(server.port, 'GET', '/executor')).json;
      resumed = status.paused === false || status.running === false;
      if (!resumed) await page.waitForTimeout(100);
    }
    check(resumed, 'Resume reached the executor');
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
if (failed) {
  console.error(failed.stack || String(failed));
  process.exit(1);
}
