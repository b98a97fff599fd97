// The assistant screen (served by `mobimo kb serve` at /): the goal menu driven by five commands,
// the plan and its execution, the robot in 3-D. Everything shown is the server's state; the page
// keeps none of its own beyond what it last received, so a reload or reconnect loses nothing.
import { Api, tokenFromLocation } from './api.js';
import { LiveFeed } from './live.js';
import { commandForKey, planSentences, renderMenu } from './menu.js';
import { View3d } from './view3d.js';

const state = { view: null, info: null, pending: Promise.resolve(), commandTimes: [], executor: null };
const banner = document.getElementById('banner');
const setConnected = (ok) => { banner.hidden = ok; };
const api = new Api(tokenFromLocation(), setConnected);
const view3d = new View3d(document.getElementById('view3d'), { modelsUrl: 'models/' });

function showView(view) {
  state.view = view;
  renderMenu(view);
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

async function refreshMenu() {
  try { showView(await api.menu()); } catch (error) {
    document.getElementById('menu-status').textContent = `menu: ${error.message}`;
  }
}

async function refreshObjects() {
  try { view3d.setObjects((await api.objects()).objects || []); } catch { /* banner shows it */ }
}

// Commands run one after another, in key order, each showing the server's reply at once.
function sendCommand(command) {
  const started = performance.now();
  state.pending = state.pending.then(async () => {
    try {
      showView(await api.command(command));
      state.commandTimes.push(performance.now() - started);
    } catch (error) {
      document.getElementById('menu-status').textContent = `${command}: ${error.message}`;
    }
  });
  return state.pending;
}

document.addEventListener('keydown', (event) => {
  const command = commandForKey(event.key);
  if (!command) return;
  event.preventDefault();
  sendCommand(command);
});

function onLive(message) {
  if (message.op === 'hello') { refreshMenu(); refreshObjects(); return; }
  if (message.op === 'pose' && Array.isArray(message.base)) {
    view3d.poseEventsSeen = true;
    view3d.setRobotPose(message.base[0], message.base[1], message.base[2]);
    return;
  }
  if (message.op === 'add' || message.op === 'update' || message.op === 'remove') {
    refreshMenu();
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
    onStatus: (ok) => { setConnected(ok); if (ok) { refreshMenu(); refreshObjects(); } },
  });
  feed.start();
}

// For tests and for anyone scripting the page from the console.
window.mobimo = { state, view3d, sendCommand, refreshMenu };
start();
