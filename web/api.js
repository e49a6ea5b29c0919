// The server's read-only JSON API and its live feed (docs/server.md "HTTP",
// docs/protocol.md "Live feed"), with the read credential as a Bearer
// header and, for the WebSocket (whose headers a browser cannot set), as
// the vlp.bearer. subprotocol. Never in a URL: URLs end up in logs.

const kFeedProtocol = "vlp.feed.v1";
// Reconnect back-off of the feed.
const kFirstRetryMs = 500;
const kMaxRetryMs = 10000;

export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

// GET a JSON document; throws ApiError with the server's message.
export async function getJson(path, credential) {
  const response = await fetch(path, {
    headers: { Authorization: `Bearer ${credential}` },
    cache: "no-store",
    credentials: "omit",
    referrerPolicy: "no-referrer",
  });
  let body = null;
  try {
    body = await response.json();
  } catch {
    // A proxy's HTML error page: no JSON to read.
  }
  if (!response.ok) {
    const message = body && body.error ? body.error.message : response.statusText;
    throw new ApiError(response.status, `${path}: ${response.status} ${message}`);
  }
  return body;
}

export function buildingPath(building, what) {
  return `/api/v1/buildings/${encodeURIComponent(building)}/${what}`;
}

// A building's feed that reconnects until closed: onMessage(object,
// receivedMs) for each message, onState(text, isError) for the connection.
export class Feed {
  constructor(building, credential, onMessage, onState) {
    this.building = building;
    this.credential = credential;
    this.onMessage = onMessage;
    this.onState = onState;
    this.retryMs = kFirstRetryMs;
    this.reconnects = 0;  // closes not asked for (1008 "too slow" among them)
    this.closed = false;
    this.socket = null;
    this.timer = null;
    this.open();
  }

  open() {
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    const url = `${scheme}//${location.host}${buildingPath(this.building, "feed")}`;
    const socket = new WebSocket(url, [kFeedProtocol, `vlp.bearer.${this.credential}`]);
    this.socket = socket;
    socket.onopen = () => {
      this.retryMs = kFirstRetryMs;
      this.onState(`Live: ${this.building}`, false);
    };
    socket.onmessage = (event) => {
      const receivedMs = performance.now();
      let message;
      try {
        message = JSON.parse(event.data);
      } catch {
        return;  // not ours to show; the server sends JSON only
      }
      if (message.version !== 1) return;
      this.onMessage(message, receivedMs);
    };
    socket.onclose = (event) => {
      if (this.closed || this.socket !== socket) return;
      ++this.reconnects;
      const why = event.reason ? `: ${event.reason}` : "";
      this.onState(`Feed closed (${event.code}${why}); reconnecting in ${(this.retryMs / 1000).toFixed(1)} s`, true);
      this.timer = setTimeout(() => this.open(), this.retryMs);
      this.retryMs = Math.min(this.retryMs * 2, kMaxRetryMs);
    };
  }

  close() {
    this.closed = true;
    clearTimeout(this.timer);
    if (this.socket) this.socket.close(1000);
  }
}
