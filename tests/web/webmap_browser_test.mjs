// The web map in headless Chromium against a live server with the demo's
// robots (started by webmap_browser_test.sh): the page loads without a
// credential, takes a read-only one, lists and draws every robot, the
// robots move, the credential survives a reload (sessionStorage) and never
// appears in the URL, and no script error or CSP violation happens. Saves
// a screenshot.
//
//   node webmap_browser_test.mjs --url URL --credential C --robots N --screenshot PNG

import { parseArgs } from "node:util";
import { Browser, findChromium, sleep } from "./cdp.mjs";
import { allListed, kReadRows, kStatus, login, notDrawn } from "./page_checks.mjs";

const kWidthPx = 1600;
const kHeightPx = 1000;
// Robots appear after their first answers; the server and robots were just started.
const kAppearTimeoutMs = 90000;
// Between the two readings of the positions.
const kMoveIntervalMs = 3000;
const kMinMoveM = 0.01;
const { values: args } = parseArgs({
  options: {
    url: { type: "string" },
    credential: { type: "string" },
    robots: { type: "string" },
    screenshot: { type: "string" },
  },
});
const robots = Number(args.robots);
const expectedIds = Array.from({ length: robots }, (_, i) => `robot-${i + 1}`);

function fail(message) {
  console.error(`FAIL: ${message}`);
  process.exitCode = 1;
  throw new Error(message);
}

async function run() {
  const executable = findChromium();
  if (!executable) {
    fail("no Chromium at /usr/bin/chromium: install Debian's chromium (deploy/install-deps.sh)");
  }
  const browser = await Browser.launch({ executable, width: kWidthPx, height: kHeightPx });
  try {
    const page = await browser.newPage(kWidthPx, kHeightPx);
    await page.navigate(args.url);
    if ((await page.evaluate("document.title")) !== "vlp live map") fail(`${args.url} is not the web map`);
    const before = await page.evaluate(kStatus);
    if (!before.startsWith("Not connected")) fail(`before a credential the page says '${before}'`);

    await page.evaluate(login(args.credential));
    let listed = await page.waitFor(allListed(expectedIds), kAppearTimeoutMs);
    if (!listed.ok) {
      const rows = await page.evaluate(kReadRows);
      const status = await page.evaluate(kStatus);
      fail(`not every robot of ${robots} listed with a position within ${kAppearTimeoutMs / 1000} s; ` +
           `status '${status}', rows ${JSON.stringify(rows)}, errors ${JSON.stringify(page.errors)}`);
    }
    const href = await page.evaluate("location.href");
    if (href.includes(args.credential)) fail(`the credential is in the URL: ${href}`);

    // A first screenshot, so that a failure below leaves one too.
    await page.screenshot(args.screenshot);
    const missing = await notDrawn(page, expectedIds);
    if (missing.length) fail(`not drawn on the map: ${missing.join(", ")}`);

    const first = await page.evaluate(kReadRows);
    await sleep(kMoveIntervalMs);
    const second = await page.evaluate(kReadRows);
    const still = expectedIds.filter((id) => {
      const a = first.find((r) => r.id === id);
      const b = second.find((r) => r.id === id);
      return !a || !b || Math.hypot(b.x - a.x, b.y - a.y) < kMinMoveM;
    });
    if (still.length) fail(`did not move in ${kMoveIntervalMs / 1000} s: ${still.join(", ")}`);

    // Charts have a few seconds by now.
    await page.screenshot(args.screenshot);
    const stats = await page.evaluate("window.vlpMap.stats()");

    // The tab keeps its credential across a reload, and the feed resumes.
    await page.navigate(args.url);
    listed = await page.waitFor(allListed(expectedIds), kAppearTimeoutMs);
    if (!listed.ok) fail("after a reload the page did not show the robots again with its kept credential");

    if (page.errors.length) fail(`errors in the page: ${page.errors.join(" | ")}`);
    console.log(`webmap browser test: ${robots} robots listed, drawn and moving; page update p50 ` +
                `${stats.p50Ms?.toFixed(1)} ms, p99 ${stats.p99Ms?.toFixed(1)} ms over ${stats.window} redraws; ` +
                `screenshot ${args.screenshot}`);
  } finally {
    await browser.close();
  }
}

run().catch((error) => {
  if (!process.exitCode) console.error(`FAIL: ${error.stack || error}`);
  process.exitCode = 1;
});
