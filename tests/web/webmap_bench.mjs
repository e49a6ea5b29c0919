// The web map's benchmark (scripts/webmap-bench.sh starts the server and
// the robots): opens the page in headless Chromium, waits until every
// robot is listed and drawn, then samples for --duration-s: the page's
// update time (message arrival to map drawn, web/update_timing.js) and the
// renderer's JS heap after a garbage collection. Prints one line per
// sample and the verdict on the target: every robot drawn, page update
// p99 under 200 ms, no memory growth.
//
//   node webmap_bench.mjs --url URL --credential C --robots N --duration-s S [--screenshot PNG]

import { parseArgs } from "node:util";
import { Browser, findChromium, sleep } from "./cdp.mjs";
import { kReadRows, kStatus, login, notDrawn } from "./page_checks.mjs";

const kWidthPx = 1600;
const kHeightPx = 1000;
const kAppearTimeoutMs = 120000;
const kSampleIntervalMs = 30000;
// The targets (docs/benchmarks.md "Web map").
const kMaxUpdateP99Ms = 200;
// Not falling behind: the feed's delay (server's answer to the page) stays
// within this, and the feed never closed on the page (1008 "too slow").
const kMaxFeedDelayP99Ms = 500;
// Heap growth from the first to the last sample that counts as none: the
// heap's own noise between collections (trails, strings of the list).
const kMaxHeapGrowthBytes = 2 * 1024 * 1024;

const { values: args } = parseArgs({
  options: {
    url: { type: "string" },
    credential: { type: "string" },
    robots: { type: "string" },
    "duration-s": { type: "string" },
    screenshot: { type: "string" },
  },
});
const robots = Number(args.robots);
const durationMs = Number(args["duration-s"]) * 1000;

async function run() {
  const executable = findChromium();
  if (!executable) throw new Error("no Chromium at /usr/bin/chromium (deploy/install-deps.sh installs it)");
  const browser = await Browser.launch({ executable, width: kWidthPx, height: kHeightPx });
  try {
    const page = await browser.newPage(kWidthPx, kHeightPx);
    await page.navigate(args.url);
    await page.evaluate(login(args.credential));
    const listed = await page.waitFor(
      `(() => { const r = ${kReadRows}; return r.filter((x) => x.state === "open" && x.cx !== null).length >= ${robots}; })()`,
      kAppearTimeoutMs, 1000);
    if (!listed.ok) throw new Error(`fewer than ${robots} robots listed within ${kAppearTimeoutMs / 1000} s: ${await page.evaluate(kStatus)}`);
    const rows = await page.evaluate(kReadRows);
    const ids = rows.map((r) => r.id);
    const samples = [];
    const end = Date.now() + durationMs;
    let worstP99 = 0;
    let worstFeedP99 = 0;
    let reconnects = 0;
    let undrawn = [];
    while (Date.now() < end) {
      await sleep(Math.min(kSampleIntervalMs, Math.max(0, end - Date.now())));
      const stats = await page.evaluate("window.vlpMap.stats()");
      const heap = await page.heapBytes(true);
      undrawn = await notDrawn(page, ids);
      samples.push({ stats, heap });
      worstP99 = Math.max(worstP99, stats.p99Ms ?? Infinity);
      worstFeedP99 = Math.max(worstFeedP99, stats.feedDelayP99Ms ?? Infinity);
      reconnects = stats.feedReconnects;
      console.log(`t=${Math.round((durationMs - (end - Date.now())) / 1000)} s: robots ${stats.robots}, ` +
                  `not drawn ${undrawn.length}, updates ${stats.updates}, messages ${stats.messages}, ` +
                  `update p50 ${stats.p50Ms?.toFixed(1)} ms p99 ${stats.p99Ms?.toFixed(1)} ms max ${stats.maxMs?.toFixed(1)} ms, draw p99 ${stats.drawP99Ms?.toFixed(1)} ms, ` +
                  `feed delay p50 ${stats.feedDelayP50Ms?.toFixed(0)} ms p99 ${stats.feedDelayP99Ms?.toFixed(0)} ms, ` +
                  `reconnects ${stats.feedReconnects}, ` +
                  `JS heap ${(heap / 1048576).toFixed(2)} MiB`);
    }
    if (args.screenshot) await page.screenshot(args.screenshot);
    const growth = samples.length > 1 ? samples[samples.length - 1].heap - samples[0].heap : 0;
    const met = undrawn.length === 0 && ids.length >= robots && worstP99 < kMaxUpdateP99Ms &&
      worstFeedP99 < kMaxFeedDelayP99Ms && reconnects === 0 && growth < kMaxHeapGrowthBytes;
    console.log(`webmap-bench: ${ids.length} robots, ${undrawn.length} not drawn; worst 30 s page update p99 ` +
                `${worstP99.toFixed(1)} ms (target < ${kMaxUpdateP99Ms}); worst feed delay p99 ${worstFeedP99.toFixed(0)} ms ` +
                `(not behind: < ${kMaxFeedDelayP99Ms}), feed reconnects ${reconnects}; JS heap ${(growth / 1048576).toFixed(2)} MiB ` +
                `from the first sample to the last (target < ${kMaxHeapGrowthBytes / 1048576}); ` +
                `errors in the page ${page.errors.length}; target ${met ? "met" : "MISSED"}`);
    if (page.errors.length) console.log(`errors: ${page.errors.slice(0, 5).join(" | ")}`);
  } finally {
    await browser.close();
  }
}

run().catch((error) => {
  console.error(`webmap-bench: ${error.stack || error}`);
  process.exitCode = 1;
});
