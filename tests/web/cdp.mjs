// Headless Chromium driven over the DevTools protocol on a pipe
// (--remote-debugging-pipe: commands on the browser's fd 3, answers and
// events on fd 4, each a JSON text ended by a NUL byte). No npm package,
// no browser download: Debian's /usr/bin/chromium and Node's own modules.

import { spawn } from "node:child_process";
import { existsSync, mkdtempSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

// A command the browser does not answer within this failed.
const kCommandTimeoutMs = 30000;

export function findChromium() {
  const candidates = [process.env.VLP_CHROMIUM, "/usr/bin/chromium", "/usr/bin/chromium-browser"];
  return candidates.find((c) => c && existsSync(c)) || null;
}

export class Browser {
  static async launch({ executable, width, height }) {
    const profile = mkdtempSync(join(tmpdir(), "vlp-chromium-"));
    const args = [
      "--headless=new", "--remote-debugging-pipe", `--user-data-dir=${profile}`,
      // As root (CI) Chromium's sandbox cannot start; the page is our own.
      "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
      "--no-default-browser-check", "--disable-extensions", "--disable-background-networking",
      "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
      `--window-size=${width},${height}`, "about:blank",
    ];
    const process_ = spawn(executable, args, { stdio: ["ignore", "ignore", "pipe", "pipe", "pipe"] });
    const browser = new Browser(process_, profile);
    await browser.send("Target.setDiscoverTargets", { discover: true });
    return browser;
  }

  constructor(process_, profile) {
    this.process = process_;
    this.profile = profile;
    this.nextId = 1;
    this.pending = new Map();
    this.listeners = [];
    this.buffer = "";
    this.stderr = "";
    process_.stderr.on("data", (d) => { this.stderr = (this.stderr + d).slice(-4000); });
    process_.stdio[4].on("data", (chunk) => this.receive(chunk));
    process_.on("exit", (code) => {
      for (const { reject } of this.pending.values()) {
        reject(new Error(`chromium exited (${code}): ${this.stderr}`));
      }
      this.pending.clear();
    });
  }

  receive(chunk) {
    this.buffer += chunk.toString("utf8");
    let end;
    while ((end = this.buffer.indexOf("\0")) >= 0) {
      const message = JSON.parse(this.buffer.slice(0, end));
      this.buffer = this.buffer.slice(end + 1);
      if (message.id !== undefined) {
        const waiting = this.pending.get(message.id);
        if (!waiting) continue;
        this.pending.delete(message.id);
        clearTimeout(waiting.timer);
        if (message.error) waiting.reject(new Error(`${waiting.method}: ${message.error.message}`));
        else waiting.resolve(message.result);
      } else {
        for (const listener of this.listeners) listener(message);
      }
    }
  }

  send(method, params = {}, sessionId = undefined) {
    const id = this.nextId++;
    const message = { id, method, params };
    if (sessionId) message.sessionId = sessionId;
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => {
        this.pending.delete(id);
        reject(new Error(`${method}: no answer within ${kCommandTimeoutMs} ms`));
      }, kCommandTimeoutMs);
      this.pending.set(id, { resolve, reject, timer, method });
      this.process.stdio[3].write(JSON.stringify(message) + "\0");
    });
  }

  on(listener) {
    this.listeners.push(listener);
  }

  async newPage(width, height) {
    const { targetId } = await this.send("Target.createTarget", { url: "about:blank" });
    const { sessionId } = await this.send("Target.attachToTarget", { targetId, flatten: true });
    const page = new Page(this, sessionId);
    await page.send("Page.enable");
    await page.send("Runtime.enable");
    await page.send("Log.enable");
    await page.send("Performance.enable");
    await page.send("Emulation.setDeviceMetricsOverride", { width, height, deviceScaleFactor: 1, mobile: false });
    return page;
  }

  async close() {
    try {
      await this.send("Browser.close");
    } catch {
      // Already gone.
    }
    await new Promise((resolve) => {
      if (this.process.exitCode !== null) resolve();
      else this.process.once("exit", resolve);
      setTimeout(() => { this.process.kill("SIGKILL"); resolve(); }, 5000);
    });
    rmSync(this.profile, { recursive: true, force: true });
  }
}

export class Page {
  constructor(browser, sessionId) {
    this.browser = browser;
    this.sessionId = sessionId;
    this.errors = [];  // uncaught exceptions, console errors, CSP reports
    this.loaded = null;
    browser.on((message) => {
      if (message.sessionId !== sessionId) return;
      const p = message.params;
      if (message.method === "Runtime.exceptionThrown") {
        this.errors.push(`exception: ${p.exceptionDetails.exception?.description || p.exceptionDetails.text}`);
      } else if (message.method === "Runtime.consoleAPICalled" && p.type === "error") {
        this.errors.push(`console.error: ${p.args.map((a) => a.value ?? a.description).join(" ")}`);
      } else if (message.method === "Log.entryAdded" && p.entry.level === "error") {
        this.errors.push(`${p.entry.source}: ${p.entry.text} ${p.entry.url || ""}`);
      } else if (message.method === "Page.loadEventFired" && this.loaded) {
        this.loaded();
      }
    });
  }

  send(method, params = {}) {
    return this.browser.send(method, params, this.sessionId);
  }

  async navigate(url) {
    const loaded = new Promise((resolve) => { this.loaded = resolve; });
    const { errorText } = await this.send("Page.navigate", { url });
    if (errorText) throw new Error(`navigating to ${url}: ${errorText}`);
    await loaded;
  }

  // The value of a JavaScript expression in the page (promises awaited).
  async evaluate(expression) {
    const { result, exceptionDetails } = await this.send("Runtime.evaluate", {
      expression, returnByValue: true, awaitPromise: true,
    });
    if (exceptionDetails) {
      throw new Error(`in the page: ${exceptionDetails.exception?.description || exceptionDetails.text}`);
    }
    return result.value;
  }

  // Polls `expression` until it is truthy; its last value either way.
  async waitFor(expression, timeoutMs, intervalMs = 250) {
    const end = Date.now() + timeoutMs;
    let value;
    while (Date.now() < end) {
      value = await this.evaluate(expression);
      if (value) return { ok: true, value };
      await sleep(intervalMs);
    }
    return { ok: false, value };
  }

  async screenshot(path) {
    const { data } = await this.send("Page.captureScreenshot", { format: "png" });
    writeFileSync(path, Buffer.from(data, "base64"));
  }

  // The renderer's JS heap in bytes (after a garbage collection if asked).
  async heapBytes(collect) {
    if (collect) await this.send("HeapProfiler.collectGarbage");
    const { metrics } = await this.send("Performance.getMetrics");
    return metrics.find((m) => m.name === "JSHeapUsedSize")?.value ?? null;
  }
}

export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}
