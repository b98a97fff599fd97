// The goal menu on screen (seed Section 6.2.3, Fig. 6.4): the goal reference on top, the choices
// below, one highlighted. Pure functions of the server's menu view (GET /menu), so the screen
// always shows exactly the server's state and a reconnect loses nothing.

/** The five commands of the menu, from the keyboard (the BCI decoder sends the same ones). */
export const KEY_COMMANDS = Object.freeze({
  ArrowUp: 'up',
  ArrowDown: 'down',
  Enter: 'select',
  Backspace: 'back',
  ' ': 'rest',
});

export function commandForKey(key) {
  return Object.prototype.hasOwnProperty.call(KEY_COMMANDS, key) ? KEY_COMMANDS[key] : null;
}

/** The text of the goal reference: the goal once fully specified, else the choices so far. */
export function goalReferenceText(view) {
  if (!view) return '';
  if (view.fully_specified && view.goal) return `${view.goal} \u2713`;
  const path = Array.isArray(view.path) ? view.path : [];
  if (path.length === 0) return 'What shall the robot do?';
  const refining = view.parameter ? ` \u2026 ${view.parameter.replace(/^\?/, '')}?` : '';
  return path.join(' \u203a ') + refining;
}

const MARKS = { check: '\u2713', arrow: '\u25b8' };

/** Renders the menu view into the page's elements (ids of index.html). */
export function renderMenu(view, doc = document) {
  doc.getElementById('goal-reference').textContent = goalReferenceText(view);
  const list = doc.getElementById('menu');
  const entries = Array.isArray(view.entries) ? view.entries : [];
  // Reuse list items: a command's effect reaches the screen without re-creating the list.
  while (list.children.length > entries.length) list.lastElementChild.remove();
  while (list.children.length < entries.length) {
    const li = doc.createElement('li');
    li.setAttribute('role', 'option');
    li.setAttribute('data-menu-item', '');
    const label = doc.createElement('span');
    label.className = 'label';
    const mark = doc.createElement('span');
    mark.className = 'mark';
    li.append(label, mark);
    list.append(li);
  }
  entries.forEach((entry, i) => {
    const li = list.children[i];
    li.children[0].textContent = entry.label;
    li.children[1].textContent = MARKS[entry.mark] || '';
    li.dataset.kind = entry.kind || '';
    li.setAttribute('aria-selected', i === view.cursor ? 'true' : 'false');
  });
  const status = doc.getElementById('menu-status');
  status.textContent = view.stale ? 'updating to the latest state\u2026'
    : `${(view.path || []).length ? `${view.candidates || 0} goals match` : `${entries.length} actions`} \u00b7 knowledge base revision ${view.kb_revision ?? '?'}`;
}

/** Highlights entry `index` (and only it), as the server's cursor would. */
export function highlightEntry(index, doc = document) {
  const list = doc.getElementById('menu');
  for (let i = 0; i < list.children.length; ++i) list.children[i].setAttribute('aria-selected', i === index ? 'true' : 'false');
}

/** The plan of a fully specified goal as sentences, one per action. */
export function planSentences(view) {
  const plan = view && view.plan;
  if (!plan || !Array.isArray(plan.steps)) return [];
  return plan.steps.map((step) => (typeof step === 'string' ? actionSentence(step) : step.sentence || actionSentence(step.action)));
}

/** "(move omnirob kitchen living-room)" -> "move omnirob: kitchen, living-room". */
export function actionSentence(action) {
  const words = String(action).replace(/[()]/g, '').trim().split(/\s+/);
  if (words.length === 0 || words[0] === '') return '';
  const [name, ...args] = words;
  return args.length ? `${name} ${args[0]}${args.length > 1 ? ': ' + args.slice(1).join(', ') : ''}` : name;
}
