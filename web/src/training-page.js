// Entry of training.html: the paradigm with parameters from the address
// (?trials=40&error=0.2&seed=1&scale=1#token=TOKEN); events go to the server's POST /events.
import { Api, tokenFromLocation } from './api.js';
import { runTraining } from './training.js';

const params = new URLSearchParams(window.location.search);
const api = new Api(tokenFromLocation());
const sent = [];
const send = async (event) => {
  const body = { source: 'bci-training', ...event };
  sent.push(body);
  try { await api.request('POST', '/events', body); } catch (error) { body.error = error.message; }
};
window.mobimoTraining = { sent, done: null };
window.mobimoTraining.done = runTraining(document.getElementById('training'), {
  trials: Number(params.get('trials') || 40),
  errorRate: Number(params.get('error') || 0.2),
  seed: Number(params.get('seed') || 1),
  timeScale: Number(params.get('scale') || 1),
  send,
});
