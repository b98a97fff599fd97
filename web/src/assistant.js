// The assistant screen (served by `mobimo kb serve` at /): the goal menu driven by five commands,
// the plan and its execution, the robot in 3-D. Everything shown is the server's state; the page
// keeps none of its own beyond what it last received, so a reload or reconnect loses nothing.
import { Api, tokenFromLocation } from './api.js';
import { LiveFeed } from './live.js';
import { actionSentence, commandForKey, highlightEntry, planSentences, renderMenu } from './menu.js';

const state = { view: null, info: null, pending: Promise.resolve(), commandTimes: [], executor: null, moves: [] };
// The banner shows while any link to the server is down: its HTTP API, the change feed, the
// executor's event feed. Each reports its own state; one down is enough.
const banner = document.getElementById('banner');
const links = { http: true, changes: true, events: true };
const setLink = (name) => (ok) => {
  links[name] = ok;
  banner.hidden = Object.values(links).every(Boolean);
};
const api = new Api(tokenFromLocation(), setLink('http'));

// The 3-D view loads after the menu: its module (three.js, urdf-loader) is most of the page's
// code, and the menu must not wait for it. What arrives meanwhile is kept and handed over.
const world = { objects: null, pose: null, view: null };
function showObjects(objects) {
  world.objects = objects;
  if (world.view) world.view.setObjects(objects);
}
function showRobotPose(pose) {
  world.pose = pose;
  if (!world.view) return;
  world.view.poseEventsSeen = true;
  world.view.setRobotPose(pose[0], pose[1], pose[2]);
}
// `?view3d=0`: the menu alone (a screen for the BCI user, a slow device), the 3-D module not loaded.
const view3dWanted = new URLSearchParams(window.location.search).get('view3d') !== '0';
document.getElementById('view3d').hidden = !view3dWanted;
const view3dLoaded = !view3dWanted ? Promise.resolve() : import('./view3d.js').then(({ profileFromSearch, View3d }) => {
  const view = new View3d(document.getElementById('view3d'), { modelsUrl: 'models/', profile: profileFromSearch(window.location.search) });
  world.view = view;
  window.mobimo.view3d = view;
  if (world.pose) showRobotPose(world.pose);
  if (world.objects) showObjects(world.objects);
}).catch((error) => { document.getElementById('view3d').textContent = `No 3-D view: ${error.message}`; });

// A newer menu view replaces an older one, never the reverse. Views reach the page by three
// paths (the reply to this page's command, a refresh after a change or a reconnect, the server's
// push of another client's command) whose replies can overtake each other; the menu's
// generation (it counts the menu's moves and knowledge-base changes) orders them.
function isOlder(view, than) {
  return than !== null && Number.isInteger(view.generation) && Number.isInteger(than.generation) &&
    view.generation < than.generation;
}

function showView(view) {
  if (isOlder(view, state.view)) return;
  if (!state.view) performance.mark('mobimo:menu');  // the benchmark's "menu on screen"
  state.view = view;
  renderMenu(view);
  highlightMoves();
  const plan = document.getElementById('plan');
  const sentences = planSentences(view);
  if (!state.executor) {
    plan.replaceChildren(...sentences.map((text) => {
      const li = document.createElement('li');
      li.textContent = text;
      return li;
    }));
  }
}

// The server's menu, at least as new as knowledge-base revision `revision` (a change notice can
// arrive a moment before the menu has applied the change: ask again shortly).
async function refreshMenu(revision = -Infinity) {
  try {
    for (let attempt = 0; attempt < 20; ++attempt) {
      const view = await api.menu();
      showView(view);
      if (!(view.kb_revision < revision)) return;
      await new Promise((resolve) => { setTimeout(resolve, 25); });
    }
  } catch (error) {
    document.getElementById('menu-status').textContent = `menu: ${error.message}`;
  }
}

async function refreshObjects() {
  try { showObjects((await api.objects()).objects || []); } catch { /* banner shows it */ }
}

// A goal the user has just finished in the menu goes to the executor when the server hosts one
// and it is idle (seed Fig. 6.1: goal, plan, confirmation of each action); the plan and the
// confirmation then arrive as executor events.
async function startFinishedGoal(before, view) {
  if (!state.executor || !view.fully_specified || !view.goal_pddl || (before && before.fully_specified)) return;
  try {
    const status = await api.executor();
    if (status.running) return;
    state.startedGoal = view.goal_pddl;
    await api.goal(view.goal_pddl);
  } catch (error) {
    document.getElementById('failure').textContent = `the goal could not be started: ${error.message}`;
  }
}

// Up and down are drawn at once, before the server replies: the menu wraps around (GoalMenu:
// cursor +-1 modulo the entries), so the new highlight is known. The reply then draws the
// server's view, which agrees; a refused or failed command draws the server's last view back.
// Moves sent and not yet answered stay applied over any view drawn meanwhile.
const MOVES = Object.freeze({ up: -1, down: 1 });
function highlightMoves() {
  const view = state.view;
  const n = view && Array.isArray(view.entries) ? view.entries.length : 0;
  if (n === 0 || state.moves.length === 0 || !Number.isInteger(view.cursor)) return;
  const shift = state.moves.reduce((a, b) => a + b, 0);
  highlightEntry((((view.cursor + shift) % n) + n) % n);
}

// Commands run one after another, in key order, each showing the server's reply at once.
function sendCommand(command) {
  const started = performance.now();
  const move = MOVES[command];
  if (move !== undefined) {
    state.moves.push(move);
    highlightMoves();
  }
  state.pending = state.pending.then(async () => {
    try {
      const before = state.view;
      let view;
      try {
        view = await api.command(command);
      } finally {
        if (move !== undefined) state.moves.shift();
      }
      showView(view);
      state.commandTimes.push(performance.now() - started);
      await startFinishedGoal(before, view);
    } catch (error) {
      if (move !== undefined && state.view) {
        renderMenu(state.view);
        highlightMoves();
      }
      document.getElementById('menu-status').textContent = `${command}: ${error.message}`;
    }
  });
  return state.pending;
}

// The executor (docs/executor.md): its events show the plan, the action waiting for
// confirmation, the running action's progress and failures in words; poses move the robot.
const exec = { waiting: null, plan: [], step: -1 };
function showPlan() {
  const plan = document.getElementById('plan');
  plan.replaceChildren(...exec.plan.map((action, i) => {
    const li = document.createElement('li');
    li.textContent = actionSentence(action);
    li.dataset.action = action;
    if (i < exec.step) li.className = 'done';
    else if (i === exec.step) li.className = exec.failed ? 'failed' : 'running';
    return li;
  }));
}
function onExecutorEvent(e) {
  if (e.type === 'pose' && Array.isArray(e.pose)) {
    showRobotPose(e.pose);
    return;
  }
  state.executor = state.executor || {};
  state.executor.last = e;
  const box = document.getElementById('confirmation');
  const failure = document.getElementById('failure');
  const progress = document.getElementById('progress');
  if ((e.type === 'planned' || e.type === 'replanned') && Array.isArray(e.plan)) {
    exec.plan = e.plan;
    exec.step = -1;
    exec.failed = false;
    failure.textContent = e.type === 'replanned' && e.reason ? `Replanned: ${e.reason}` : '';
    showPlan();
  } else if (e.type === 'waiting_for_confirmation') {
    exec.waiting = e.action;
    document.getElementById('confirm-text').textContent = `Shall the robot ${actionSentence(e.action)}?`;
    box.hidden = false;
  } else if (e.type === 'confirmed' || e.type === 'refused') {
    exec.waiting = null;
    box.hidden = true;
  } else if (e.type === 'action_started') {
    exec.step = Number.isInteger(e.step) ? e.step : exec.plan.indexOf(e.action);
    exec.failed = false;
    progress.value = 0;
    document.getElementById('progress-label').textContent = `Running: ${actionSentence(e.action)}`;
    showPlan();
  } else if (e.type === 'progress' && Number.isFinite(e.progress)) {
    progress.value = e.progress;
  } else if (e.type === 'action_succeeded') {
    progress.value = 1;
    exec.step += 1;
    showPlan();
  } else if (e.type === 'action_failed') {
    exec.failed = true;
    failure.textContent = e.reason || `${actionSentence(e.action)} failed`;
    showPlan();
  } else if (e.type === 'interrupted') {
    document.getElementById('progress-label').textContent = 'Interrupted: the robot stopped';
  } else if (e.type === 'finished') {
    box.hidden = true;
    exec.waiting = null;
    document.getElementById('progress-label').textContent = `Finished: ${e.status}`;
    if (e.status !== 'succeeded' && e.reason) failure.textContent = e.reason;
  }
}
const act = (promise) => promise.catch((error) => { document.getElementById('failure').textContent = error.message; });
document.getElementById('confirm-yes').addEventListener('click', () => act(api.confirm(true, exec.waiting)));
document.getElementById('confirm-no').addEventListener('click', () => act(api.confirm(false, exec.waiting)));
document.getElementById('interrupt').addEventListener('click', () => act(api.interrupt()));
document.getElementById('resume').addEventListener('click', () => act(api.resume()));

document.addEventListener('keydown', (event) => {
  // while an action waits for confirmation, Enter confirms and Backspace refuses it
  if (exec.waiting && (event.key === 'Enter' || event.key === 'Backspace')) {
    event.preventDefault();
    act(api.confirm(event.key === 'Enter', exec.waiting));
    return;
  }
  const command = commandForKey(event.key);
  if (!command) return;
  event.preventDefault();
  sendCommand(command);
});

function onLive(message) {
  if (message.op === 'hello') return;  // onStatus(true) has refreshed menu and objects
  if (message.op === 'pose' && Array.isArray(message.base)) {
    showRobotPose(message.base);
    return;
  }
  if (message.op === 'menu' && message.view) {
    showView(message.view);  // a command of another client (the BCI decoder)
    return;
  }
  if (message.op === 'add' || message.op === 'update' || message.op === 'remove') {
    refreshMenu(message.revision);
    refreshObjects();
  }
}

async function start() {
  try {
    state.info = await api.info();
  } catch (error) {
    document.getElementById('menu-status').textContent = `server: ${error.message}`;
    setTimeout(start, 1000);
    return;
  }
  await Promise.all([refreshMenu(), refreshObjects()]);
  const feed = new LiveFeed({
    host: window.location.hostname,
    port: state.info.websocket_port,
    onMessage: onLive,
    onStatus: (ok) => { setLink('changes')(ok); if (ok) { refreshMenu(); refreshObjects(); } },
  });
  feed.start();
  try {
    state.executor = { status: await api.executor() };
  } catch { state.executor = null; }
  if (state.executor) {
    new LiveFeed({ host: window.location.hostname, port: state.info.websocket_port, path: '/events',
      onMessage: (m) => { if (m.op !== 'hello') onExecutorEvent(m); }, onStatus: setLink('events') }).start();
  }
}

// For tests and for anyone scripting the page from the console.
// view3d: null until the 3-D module has loaded (view3dLoaded resolves then).
window.mobimo = { state, view3d: null, view3dLoaded, sendCommand, refreshMenu, exec, links };
start();
