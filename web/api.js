// The server's read-only JSON API and its live feed (docs/server.md "HTTP",
// docs/protocol.md "Live feed"), with the read credential as a Bearer
// header and, for the WebSocket (whose headers a browser cannot set), as
// the vlp.bearer. subprotocol. Never in a URL: URLs end up in logs.

const kFeedProtocol = "vlp.feed.v1";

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
// receivedMs) for each message (receivedMs on this page's
// performance.now() clock, when it arrived in feed_worker.js, which reads
// the socket), onState(text, isError) for the connection.
export class Feed {
  constructor(building, credential, onMessage, onState) {
    this.reconnects = 0;  // closes not asked for (1008 "too slow" among them)
    this.worker = new Worker("feed_worker.js", { type: "module" });
    this.worker.onmessage = ({ data }) => {
      if (data.type === "messages") {
        for (let i = 0; i < data.texts.length; ++i) {
          let message;
          try {
            message = JSON.parse(data.texts[i]);
          } catch {
            continue;  // not ours to show; the server sends JSON only
          }
          if (message.version === 1) onMessage(message, data.arrivedMs[i] - performance.timeOrigin);
        }
        this.worker.postMessage({ type: "taken" });
      } else if (data.type === "state") {
        onState(data.isError ? data.text : `Live: ${building}`, data.isError);
      } else if (data.type === "reconnect") {
        ++this.reconnects;
      }
    };
    const scheme = location.protocol === "https:" ? "wss:" : "ws:";
    this.worker.postMessage({
      type: "open",
      url: `${scheme}//${location.host}${buildingPath(building, "feed")}`,
      protocols: [kFeedProtocol, `vlp.bearer.${credential}`],
    });
  }

  close() {
    this.worker.postMessage({ type: "close" });
    // After the close is sent: the worker's socket goes with it.
    setTimeout(() => this.worker.terminate(), 1000);
  }
}
