// The live feed: the knowledge base's WebSocket (changes, and the executor's events when it runs).
// Reconnects with back-off after a loss and resumes from the last revision seen, so no change is
// missed; `onStatus(false)` shows the banner while disconnected.

export class LiveFeed {
  constructor({ host, port, path = '/changes', onMessage, onStatus }) {
    this.host = host;
    this.path = path;
    this.port = port;
    this.onMessage = onMessage;
    this.onStatus = onStatus;
    this.revision = null;
    this.delayMs = 250;
    this.closed = false;
  }

  start() {
    if (this.closed || this.port < 0) return;
    const since = this.revision === null || this.path !== '/changes' ? '' : `?since=${this.revision}`;
    const socket = new WebSocket(`ws://${this.host}:${this.port}${this.path}${since}`);
    this.socket = socket;
    socket.onopen = () => { this.delayMs = 250; this.onStatus(true); };
    socket.onmessage = (event) => {
      let message;
      try { message = JSON.parse(event.data); } catch { return; }
      if (typeof message.revision === 'number' && message.op !== 'hello') this.revision = message.revision;
      if (message.op === 'hello' && this.revision === null) this.revision = message.revision;
      this.onMessage(message);
    };
    socket.onclose = () => {
      if (this.closed) return;
      this.onStatus(false);
      setTimeout(() => this.start(), this.delayMs);
      this.delayMs = Math.min(this.delayMs * 2, 4000);
    };
    socket.onerror = () => socket.close();
  }

  stop() {
    this.closed = true;
    if (this.socket) this.socket.close();
  }
}
