// The live feed read off the page's main thread: a main thread busy for a
// moment (building the table, a garbage collection) must not stop the
// socket being read, or the server drops the page as too slow (its queue
// holds 256 messages, 85 ms of 300 robots at 10 Hz). Here the messages
// wait instead, up to kMaxQueuedMessages, and go to the page in batches,
// the next one only once the page has taken the last (so that they wait
// here, where the bound is, not in the page's event queue).
//
// From the page: {type: "open", url, protocols}, {type: "taken"}, {type: "close"}.
// To the page: {type: "messages", texts, arrivedMs} (arrival as
// performance.timeOrigin + performance.now()), {type: "state", text, isError}.

// Reconnect back-off.
const kFirstRetryMs = 500;
const kMaxRetryMs = 10000;
// 10 s of 300 robots at 10 Hz; a page further behind starts again from a
// fresh snapshot.
const kMaxQueuedMessages = 30000;

let url = "";
let protocols = [];
let socket = null;
let retryMs = kFirstRetryMs;
let retryTimer = null;
let closed = false;
let texts = [];
let arrivedMs = [];
let pageBusy = false;  // a batch was posted and not yet taken

function state(text, isError) {
  postMessage({ type: "state", text, isError });
}

function post() {
  if (pageBusy || texts.length === 0) return;
  pageBusy = true;
  postMessage({ type: "messages", texts, arrivedMs });
  texts = [];
  arrivedMs = [];
}

function reconnect(text) {
  state(`${text}; reconnecting in ${(retryMs / 1000).toFixed(1)} s`, true);
  postMessage({ type: "reconnect" });
  retryTimer = setTimeout(open, retryMs);
  retryMs = Math.min(retryMs * 2, kMaxRetryMs);
}

function open() {
  const ws = new WebSocket(url, protocols);
  socket = ws;
  ws.onopen = () => {
    retryMs = kFirstRetryMs;
    state("Live", false);
  };
  ws.onmessage = (event) => {
    texts.push(event.data);
    arrivedMs.push(performance.timeOrigin + performance.now());
    if (texts.length > kMaxQueuedMessages) {
      socket = null;
      ws.close(1000);
      texts = [];
      arrivedMs = [];
      reconnect(`The page fell ${kMaxQueuedMessages} messages behind the feed`);
      return;
    }
    post();
  };
  ws.onclose = (event) => {
    if (closed || socket !== ws) return;
    const why = event.reason ? `: ${event.reason}` : "";
    reconnect(`Feed closed (${event.code}${why})`);
  };
}

onmessage = ({ data }) => {
  if (data.type === "open") {
    url = data.url;
    protocols = data.protocols;
    open();
  } else if (data.type === "taken") {
    pageBusy = false;
    post();
  } else if (data.type === "close") {
    closed = true;
    clearTimeout(retryTimer);
    if (socket) socket.close(1000);
  }
};
