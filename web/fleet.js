// The robots of one building as the feed tells them: each robot's latest
// position, a short trail, its source, when it was received and how late,
// and the fleet's counts per second for the charts.

// The trail: positions kept per robot (3 s at the feed's 10 Hz).
export const kTrailPoints = 30;
// Feed delays kept per robot for its latency (the median of these).
const kLatencySamples = 20;
// Robots drawn at most: beyond it a snapshot's or the feed's extra robots
// are ignored (the feed serves up to the server's robots per building).
export const kMaxRobots = 5000;

// The 2x2 x-y block of a row-major 6x6 covariance (REP-103 order).
function planarCovariance(covariance) {
  if (!Array.isArray(covariance) || covariance.length !== 36) return null;
  return { xx: covariance[0], xy: covariance[1], yy: covariance[7] };
}

function median(values) {
  if (values.length === 0) return null;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

class Robot {
  constructor(id) {
    this.id = id;
    this.sessionId = "";
    this.open = false;
    this.pose = null;            // {x_m, y_m, z_m, yaw_rad}
    this.covariance = null;      // {xx, xy, yy}
    this.source = "";            // "vlp" or "odometry"
    this.receivedMs = null;      // performance.now() when the position arrived
    this.fixRate = null;         // VLP fixes per frame answered (the server's, /robots)
    this.trailX = new Float64Array(kTrailPoints);
    this.trailY = new Float64Array(kTrailPoints);
    this.trailLength = 0;
    this.trailNext = 0;
    this.latenciesMs = [];
    this.drawnAt = null;         // {x, y} in the canvas's pixels, set by the map view
  }

  addToTrail(x, y) {
    this.trailX[this.trailNext] = x;
    this.trailY[this.trailNext] = y;
    this.trailNext = (this.trailNext + 1) % kTrailPoints;
    this.trailLength = Math.min(this.trailLength + 1, kTrailPoints);
  }

  // The trail's points, oldest first: fn(x, y) for each.
  forEachTrailPoint(fn) {
    const start = (this.trailNext - this.trailLength + kTrailPoints) % kTrailPoints;
    for (let i = 0; i < this.trailLength; ++i) {
      const k = (start + i) % kTrailPoints;
      fn(this.trailX[k], this.trailY[k]);
    }
  }

  latencyMs() {
    return median(this.latenciesMs);
  }
}

export class Fleet {
  constructor() {
    this.robots = new Map();
    this.version = 0;     // bumped by every change the map view or list shows
    this.second = newSecond();
  }

  robot(id) {
    let robot = this.robots.get(id);
    if (!robot && this.robots.size < kMaxRobots) {
      robot = new Robot(id);
      this.robots.set(id, robot);
    }
    return robot;
  }

  // A snapshot replaces what was known (a reconnect starts from it).
  reset(snapshotRobots, receivedMs) {
    this.robots.clear();
    for (const entry of snapshotRobots || []) {
      const robot = this.robot(entry.robot_id);
      if (!robot) break;
      this.applyCounts(robot, entry);
      if (entry.position) this.applyPosition(robot, entry.position, receivedMs, false);
    }
    ++this.version;
  }

  // /robots and the snapshot: session state and fix rate.
  applyCounts(robot, entry) {
    robot.sessionId = entry.session_id || robot.sessionId;
    robot.open = Boolean(entry.session_open);
    robot.fixRate = typeof entry.fix_rate === "number" ? entry.fix_rate : null;
  }

  updateCounts(entries) {
    for (const entry of entries || []) {
      const robot = this.robots.get(entry.robot_id);
      if (robot) this.applyCounts(robot, entry);
    }
    ++this.version;
  }

  // A position message, or a snapshot's position (not counted as live);
  // a live one's feed delay in ms.
  applyPosition(robot, position, receivedMs, live) {
    const pose = position.pose;
    if (!pose || !Number.isFinite(pose.x_m) || !Number.isFinite(pose.y_m)) return null;
    robot.pose = pose;
    robot.covariance = planarCovariance(position.covariance);
    robot.source = position.source;
    robot.receivedMs = receivedMs;
    robot.addToTrail(pose.x_m, pose.y_m);
    if (!live) return null;
    // The feed's delay: the server's answer to this page, on the two
    // clocks (the same machine's, or NTP-synchronised ones).
    const latency = Date.now() - position.answered_unix_ns / 1e6;
    robot.latenciesMs.push(latency);
    if (robot.latenciesMs.length > kLatencySamples) robot.latenciesMs.shift();
    this.second.latenciesMs.push(latency);
    if (position.source === "vlp") ++this.second.vlp;
    else ++this.second.odometry;
    return latency;
  }

  // The position's feed delay in ms (null if not shown).
  position(message, receivedMs) {
    const robot = this.robot(message.robot_id);
    if (!robot) return null;
    robot.sessionId = message.session_id;
    robot.open = true;
    ++this.version;
    return this.applyPosition(robot, message, receivedMs, true);
  }

  joined(message) {
    const robot = this.robot(message.robot_id);
    if (!robot) return;
    robot.sessionId = message.session_id;
    robot.open = true;
    robot.fixRate = null;
    ++this.version;
  }

  left(message) {
    const robot = this.robots.get(message.robot_id);
    if (!robot || robot.sessionId !== message.session_id) return;
    robot.open = false;
    ++this.version;
  }

  // The last second's counts for the charts, and a fresh second.
  takeSecond() {
    const s = this.second;
    this.second = newSecond();
    const sorted = s.latenciesMs.sort((a, b) => a - b);
    const at = (q) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : null);
    return { vlp: s.vlp, odometry: s.odometry, latencyP50Ms: at(0.5), latencyP99Ms: at(0.99) };
  }
}

function newSecond() {
  return { vlp: 0, odometry: 0, latenciesMs: [] };
}
