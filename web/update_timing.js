// How late the page shows what arrives: for each redraw, from the arrival
// of the oldest message it shows to the end of the drawing (and how long
// the drawing itself took). Kept in a ring
// (no performance marks, whose buffer grows for as long as the page runs),
// read by the page's footer line, tests and scripts/webmap-bench.sh
// through window.vlpMap.stats().

const kSamples = 2048;

export class UpdateTiming {
  constructor() {
    this.samples = new Float64Array(kSamples);
    this.drawSamples = new Float64Array(kSamples);
    this.count = 0;       // all samples ever
    this.messages = 0;
    // The feed's delay of each position (server's answer to its arrival
    // here): grows without bound if the page falls behind the feed.
    this.feedDelays = new Float64Array(kSamples);
    this.feedCount = 0;
  }

  recordFeedDelay(delayMs) {
    this.feedDelays[this.feedCount % kSamples] = delayMs;
    ++this.feedCount;
  }

  // One redraw: from the oldest message it shows, and the drawing alone.
  record(durationMs, drawMs) {
    this.samples[this.count % kSamples] = durationMs;
    this.drawSamples[this.count % kSamples] = drawMs;
    ++this.count;
  }

  // Quantiles of the last kSamples redraws and positions.
  stats() {
    const n = Math.min(this.count, kSamples);
    const quantiles = (ring, n) => {
      const sorted = Array.from(ring.subarray(0, n)).sort((a, b) => a - b);
      return (q) => (n ? sorted[Math.min(n - 1, Math.floor(q * n))] : null);
    };
    const update = quantiles(this.samples, n);
    const draw = quantiles(this.drawSamples, n);
    const feed = quantiles(this.feedDelays, Math.min(this.feedCount, kSamples));
    return {
      updates: this.count, messages: this.messages, window: n,
      p50Ms: update(0.5), p99Ms: update(0.99), maxMs: update(1), drawP50Ms: draw(0.5), drawP99Ms: draw(0.99),
      feedDelayP50Ms: feed(0.5), feedDelayP99Ms: feed(0.99),
    };
  }
}
