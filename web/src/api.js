// The knowledge-base server's HTTP API (docs/knowledge_base.md), same origin as this page.
// The bearer token for commands comes from the page address: http://HOST:PORT/#token=TOKEN.

export function tokenFromLocation(loc = window.location) {
  const match = /(?:^|[#&])token=([^&]+)/.exec(loc.hash || '');
  return match ? decodeURIComponent(match[1]) : '';
}

export class Api {
  constructor(token, onConnectionChange) {
    this.token = token;
    this.onConnectionChange = onConnectionChange || (() => {});
  }

  async request(method, path, body) {
    const headers = { Accept: 'application/json' };
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    if (method !== 'GET' && this.token) headers.Authorization = `Bearer ${this.token}`;
    let response;
    try {
      response = await fetch(path, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
    } catch (error) {
      this.onConnectionChange(false);
      throw error;
    }
    this.onConnectionChange(true);
    const text = await response.text();
    let json = null;
    try { json = text ? JSON.parse(text) : null; } catch { json = { error: text }; }
    if (!response.ok) {
      const error = new Error((json && json.error) || `${method} ${path}: HTTP ${response.status}`);
      error.status = response.status;
      throw error;
    }
    return json;
  }

  info() { return this.request('GET', '/'); }
  menu() { return this.request('GET', '/menu'); }
  command(command) { return this.request('POST', '/menu/command', { command }); }
  objects() { return this.request('GET', '/objects'); }
  executor() { return this.request('GET', '/executor'); }
  goal(goal) { return this.request('POST', '/goal', { goal }); }
  confirm(accept, action) { return this.request('POST', '/confirm', { accept, action }); }
  interrupt() { return this.request('POST', '/interrupt', {}); }
  resume() { return this.request('POST', '/resume', {}); }
}
