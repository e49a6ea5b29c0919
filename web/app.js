// The live web map (docs/server.md "Web map"): asks for a read-only
// credential, lists the buildings it may read, draws the chosen building's
// LEDs and its robots from the live feed, and lists the robots with their
// state, fix rate and latency.

import { ApiError, Feed, buildingPath, getJson } from "./api.js";
import { FleetCharts } from "./charts.js";
import { Fleet } from "./fleet.js";
import { MapView } from "./map_view.js";
import { RobotList } from "./robot_list.js";
import { UpdateTiming } from "./update_timing.js";

// Per tab, gone when it closes; never in a URL, a cookie or localStorage.
const kCredentialKey = "vlp.map.credential";
// The list's refresh (right after a redraw), the server's counts (/robots:
// fix rates), the charts.
const kListIntervalMs = 250;
const kCountsIntervalMs = 2000;
const kChartIntervalMs = 1000;
// Redrawn at least this often without news, so that fix ages fade.
const kIdleRedrawMs = 500;
// While the credential sees no building with a map (a new server before
// its first map upload), the listing is asked for again this often.
const kBuildingsRetryMs = 5000;

const $ = (id) => document.getElementById(id);

class App {
  constructor() {
    this.fleet = new Fleet();
    this.view = new MapView($("map"));
    this.list = new RobotList($("robot-rows"), $("summary"));
    this.charts = new FleetCharts($("chart-fixes"), $("chart-latency"));
    this.timing = new UpdateTiming();
    this.credential = sessionStorage.getItem(kCredentialKey) || "";
    this.building = "";
    this.feed = null;
    this.drawnVersion = -1;
    this.lastDrawMs = 0;
    this.lastListMs = 0;
    this.oldestUndrawnMs = null;  // arrival of the oldest message not yet drawn
    this.mapVersion = null;
    this.timers = [];
    this.retry = null;  // the next listing while none was seen

    $("login").addEventListener("submit", (event) => {
      event.preventDefault();
      this.credential = $("credential").value.trim();
      $("credential").value = "";
      this.start();
    });
    $("forget").addEventListener("click", () => this.forget("Credential forgotten"));
    $("building").addEventListener("change", () => this.choose($("building").value));
    requestAnimationFrame(() => this.frame());
    if (this.credential) this.start();
  }

  status(text, isError) {
    $("status").textContent = text;
    $("status").classList.toggle("error", Boolean(isError));
  }

  failed(error) {
    if (error instanceof ApiError && (error.status === 401 || error.status === 403)) {
      this.forget(`${error.message}: enter a read-only credential of this server`);
      return;
    }
    this.status(error.message, true);
  }

  forget(text) {
    this.stop();
    sessionStorage.removeItem(kCredentialKey);
    this.credential = "";
    $("login").hidden = false;
    $("forget").hidden = true;
    this.status(text, true);
  }

  async start() {
    clearTimeout(this.retry);
    this.status("Connecting…", false);
    try {
      const listing = await getJson("/api/v1/buildings", this.credential);
      sessionStorage.setItem(kCredentialKey, this.credential);
      $("login").hidden = true;
      $("forget").hidden = false;
      const select = $("building");
      select.replaceChildren();
      for (const b of listing.buildings) {
        const option = document.createElement("option");
        option.value = b.building;
        option.textContent = `${b.building} (${b.led_count} LEDs)`;
        select.appendChild(option);
      }
      select.disabled = listing.buildings.length < 2;
      if (listing.buildings.length === 0) {
        this.status("This credential sees no building with a map yet; asking again", true);
        this.retry = setTimeout(() => this.start(), kBuildingsRetryMs);
        return;
      }
      // A building in the fragment (#lab-a) is chosen; it holds no secret.
      const wanted = decodeURIComponent(location.hash.slice(1));
      const names = listing.buildings.map((b) => b.building);
      this.choose(names.includes(wanted) ? wanted : names[0]);
    } catch (error) {
      this.failed(error);
    }
  }

  stop() {
    clearTimeout(this.retry);
    if (this.feed) this.feed.close();
    this.feed = null;
    for (const timer of this.timers) clearInterval(timer);
    this.timers = [];
  }

  async choose(building) {
    this.stop();
    this.building = building;
    $("building").value = building;
    history.replaceState(null, "", `#${encodeURIComponent(building)}`);
    this.fleet.reset([], performance.now());
    try {
      await this.loadMap();
    } catch (error) {
      this.failed(error);
      return;
    }
    this.feed = new Feed(building, this.credential, (m, at) => this.onMessage(m, at), (t, e) => this.status(t, e));
    this.timers.push(setInterval(() => this.refreshCounts(), kCountsIntervalMs));
    this.timers.push(setInterval(() => this.charts.push(Date.now() / 1000, this.fleet.takeSecond()), kChartIntervalMs));
  }

  async loadMap() {
    const map = await getJson(buildingPath(this.building, "map"), this.credential);
    this.mapVersion = map.map_version;
    this.view.setLeds(map.leds);
    this.drawnVersion = -1;
  }

  async refreshCounts() {
    try {
      const answer = await getJson(buildingPath(this.building, "robots"), this.credential);
      this.fleet.updateCounts(answer.robots);
    } catch (error) {
      this.failed(error);
    }
  }

  onMessage(message, receivedMs) {
    if (message.building !== this.building) return;
    ++this.timing.messages;
    if (this.oldestUndrawnMs === null) this.oldestUndrawnMs = receivedMs;
    switch (message.type) {
      case "snapshot": this.fleet.reset(message.robots, receivedMs); break;
      case "position": {
        const delayMs = this.fleet.position(message, receivedMs);
        if (delayMs !== null) this.timing.recordFeedDelay(delayMs);
        break;
      }
      case "session_joined": this.fleet.joined(message); break;
      case "session_left": this.fleet.left(message); break;
      case "map_version":
        if (message.map_version !== this.mapVersion) this.loadMap().catch((error) => this.failed(error));
        break;
      default: break;  // a type of a later version 1: ignored
    }
  }

  frame() {
    const now = performance.now();
    const news = this.fleet.version !== this.drawnVersion || this.view.resized;
    if (news || now - this.lastDrawMs > kIdleRedrawMs) {
      this.view.resized = false;
      this.drawnVersion = this.fleet.version;
      this.view.draw(this.fleet, now);
      this.lastDrawMs = now;
      if (this.oldestUndrawnMs !== null) {
        const drawn = performance.now();
        this.timing.record(drawn - this.oldestUndrawnMs, drawn - now);
        this.oldestUndrawnMs = null;
      }
      if (now - this.lastListMs >= kListIntervalMs) {
        this.list.update(this.fleet, now, this.view.frames);
        this.lastListMs = now;
      }
    }
    requestAnimationFrame(() => this.frame());
  }
}

const app = new App();
// For tests and scripts/webmap-bench.sh: the page's own measurements.
window.vlpMap = {
  stats: () => ({
    ...app.timing.stats(), robots: app.fleet.robots.size, building: app.building,
    feedReconnects: app.feed ? app.feed.reconnects : 0,
  }),
};
