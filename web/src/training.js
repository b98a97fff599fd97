// The BCI training paradigm (seed Section 6.1, line ~1486) as a screen: a fixation circle; a cue
// image for 0.5 s naming the mental task; after a random 1-7 s a disk for 0.2 s marks the task's
// end; then the GUI performs the cued action, wrong with a configurable error rate (20 % by
// default, the seed's simulated feedback). Each cue and action is an event sent to the server
// (POST /events), so a recording can be annotated with them. Timing and randomness are
// parameters so that tests can run the paradigm fast and reproducibly.

export const MENTAL_TASKS = Object.freeze([
  { task: 'right-hand', command: 'down', symbol: '\u270b' },
  { task: 'feet', command: 'up', symbol: '\u{1F9B6}' },
  { task: 'rotation', command: 'select', symbol: '\u27f3' },
  { task: 'words', command: 'back', symbol: 'A\u2026' },
  { task: 'rest', command: 'rest', symbol: '\u2014' },
]);

/** A small seeded generator (mulberry32): the same seed gives the same trial sequence. */
export function seededRandom(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** The trial plan: cue, task duration in [1, 7] s, and the action the GUI performs. */
export function planTrials({ trials, errorRate = 0.2, seed = 1 }) {
  const random = seededRandom(seed);
  const out = [];
  for (let i = 0; i < trials; i += 1) {
    const cue = MENTAL_TASKS[Math.floor(random() * MENTAL_TASKS.length)];
    const taskSeconds = 1 + 6 * random();
    const wrong = random() < errorRate;
    let performed = cue;
    if (wrong) {
      const others = MENTAL_TASKS.filter((m) => m !== cue);
      performed = others[Math.floor(random() * others.length)];
    }
    out.push({ index: i, cue: cue.task, task_s: taskSeconds, performed: performed.task, command: performed.command, correct: !wrong });
  }
  return out;
}

/** Runs the paradigm on the page's #training element; `timeScale` < 1 runs it faster. */
export async function runTraining(root, { trials = 10, errorRate = 0.2, seed = 1, timeScale = 1, send = async () => {} }) {
  const sleep = (s) => new Promise((resolve) => setTimeout(resolve, s * 1000 * timeScale));
  const fixation = root.querySelector('[data-fixation]');
  const cue = root.querySelector('[data-cue]');
  const disk = root.querySelector('[data-disk]');
  const action = root.querySelector('[data-action]');
  const plan = planTrials({ trials, errorRate, seed });
  for (const trial of plan) {
    fixation.hidden = false;
    cue.textContent = MENTAL_TASKS.find((m) => m.task === trial.cue).symbol;
    cue.dataset.task = trial.cue;
    cue.hidden = false;
    await send({ type: 'cue', trial: trial.index, task: trial.cue });
    await sleep(0.5);
    cue.hidden = true;
    await sleep(trial.task_s);
    disk.hidden = false;
    await sleep(0.2);
    disk.hidden = true;
    action.textContent = `${trial.performed} \u2192 ${trial.command}${trial.correct ? '' : ' (error)'}`;
    await send({ type: 'action', trial: trial.index, task: trial.performed, command: trial.command, correct: trial.correct });
  }
  fixation.hidden = true;
  return plan;
}
