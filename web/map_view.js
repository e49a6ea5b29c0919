// The building drawn on a canvas, REP-103: x to the right, y up (the
// canvas's y runs down, so every y is flipped), yaw counter-clockwise from
// x. A canvas rather than an element per robot: 300 robots at 10 Hz redraw
// in a few milliseconds this way.

// Around the LEDs and robots, so nothing sits on the edge.
const kMarginM = 1.0;
// The covariance ellipse at 95 % (chi-square, 2 degrees of freedom).
const kEllipseChi2 = 5.991;
// An ellipse wider than this is drawn at this size (a lost robot's
// covariance would otherwise cover the building).
const kMaxEllipseRadiusM = 5.0;
// Fix age fading: fully drawn when fresh, faintest (kMinAlpha) after kFadeS.
const kFadeS = 10.0;
const kMinAlpha = 0.25;
// Steps of fading: robots on one step are drawn together.
const kFadeSteps = 4;
// Labels only while they do not cover each other.
const kMaxLabelledRobots = 40;
const kMaxLabelledLeds = 150;
const kRobotRadiusPx = 6;
// A trail's step longer than this is a jump (a looped recording, a robot
// relocalised), not a path: the trail is broken there.
const kMaxTrailStepM = 1.0;
const kHeadingPx = 16;

const kColours = {
  vlp: "#1f6fb5",
  odometry: "#e07b00",
  left: "#8a8a8a",
  led: "#d4a800",
  grid: "#e3e3dc",
  text: "#333333",
  background: "#fbfbf8",
};

export class MapView {
  constructor(canvas) {
    this.canvas = canvas;
    this.context = canvas.getContext("2d", { alpha: false });
    this.leds = [];
    this.bounds = null;  // {minX, maxX, minY, maxY} in metres; only grows
    this.pixelRatio = 1;
    this.resized = false;
    this.frames = 0;  // redraws, also on the canvas as data-frame (robot_list.js)
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    this.pixelRatio = window.devicePixelRatio || 1;
    this.canvas.width = Math.max(1, Math.round(this.canvas.clientWidth * this.pixelRatio));
    this.canvas.height = Math.max(1, Math.round(this.canvas.clientHeight * this.pixelRatio));
    this.resized = true;
  }

  setLeds(leds) {
    this.leds = leds;
    this.bounds = null;
    for (const led of leds) this.include(led.x, led.y);
  }

  include(x, y) {
    if (!this.bounds) {
      this.bounds = { minX: x, maxX: x, minY: y, maxY: y };
      return;
    }
    const b = this.bounds;
    b.minX = Math.min(b.minX, x);
    b.maxX = Math.max(b.maxX, x);
    b.minY = Math.min(b.minY, y);
    b.maxY = Math.max(b.maxY, y);
  }

  // Metres to canvas pixels, fitted to the bounds with one scale for both axes.
  transform() {
    const b = this.bounds || { minX: 0, maxX: 10, minY: 0, maxY: 10 };
    const w = this.canvas.width;
    const h = this.canvas.height;
    const spanX = b.maxX - b.minX + 2 * kMarginM;
    const spanY = b.maxY - b.minY + 2 * kMarginM;
    const scale = Math.min(w / spanX, h / spanY);
    const cx = (b.minX + b.maxX) / 2;
    const cy = (b.minY + b.maxY) / 2;
    return { scale, x: (xm) => w / 2 + (xm - cx) * scale, y: (ym) => h / 2 - (ym - cy) * scale };
  }

  draw(fleet, nowMs) {
    for (const robot of fleet.robots.values()) {
      if (robot.pose) this.include(robot.pose.x_m, robot.pose.y_m);
    }
    const ctx = this.context;
    const t = this.transform();
    const px = this.pixelRatio;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.globalAlpha = 1;
    ctx.fillStyle = kColours.background;
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    this.drawGrid(t, px);
    this.drawLeds(t, px);
    this.drawRobots(fleet, t, px, nowMs);
    ctx.globalAlpha = 1;
    this.canvas.dataset.frame = String(++this.frames);
  }

  // Robots of one colour and fading step share their paths: a few dozen
  // strokes and fills per redraw rather than five per robot.
  drawRobots(fleet, t, px, nowMs) {
    const groups = new Map();
    for (const robot of fleet.robots.values()) {
      if (!robot.pose) {
        robot.drawnAt = null;
        continue;
      }
      const colour = robot.open ? kColours[robot.source] || kColours.vlp : kColours.left;
      const ageS = (nowMs - robot.receivedMs) / 1000;
      const alpha = Math.max(kMinAlpha, 1 - ageS / kFadeS);
      const step = Math.ceil(alpha * kFadeSteps) / kFadeSteps;
      const key = `${colour}|${step}`;
      let group = groups.get(key);
      if (!group) {
        group = { colour, alpha: step, robots: [] };
        groups.set(key, group);
      }
      group.robots.push(robot);
      robot.drawnAt = { x: Math.round(t.x(robot.pose.x_m)), y: Math.round(t.y(robot.pose.y_m)) };
    }
    const ctx = this.context;
    for (const { colour, alpha, robots } of groups.values()) {
      ctx.strokeStyle = colour;
      ctx.fillStyle = colour;

      ctx.globalAlpha = alpha * 0.5;
      ctx.lineWidth = 1.5 * px;
      ctx.beginPath();
      for (const robot of robots) {
        let lastX = NaN;
        let lastY = NaN;
        robot.forEachTrailPoint((xm, ym) => {
          // NaN on the first point: a move.
          if (Math.hypot(xm - lastX, ym - lastY) <= kMaxTrailStepM) ctx.lineTo(t.x(xm), t.y(ym));
          else ctx.moveTo(t.x(xm), t.y(ym));
          lastX = xm;
          lastY = ym;
        });
      }
      ctx.stroke();

      ctx.globalAlpha = alpha * 0.8;
      ctx.lineWidth = px;
      ctx.beginPath();
      for (const robot of robots) this.addEllipse(robot.covariance, robot.drawnAt, t.scale, px);
      ctx.stroke();

      ctx.globalAlpha = alpha;
      ctx.beginPath();
      for (const robot of robots) {
        const { x, y } = robot.drawnAt;
        ctx.moveTo(x + kRobotRadiusPx * px, y);
        ctx.arc(x, y, kRobotRadiusPx * px, 0, 2 * Math.PI);
      }
      ctx.fill();
      ctx.lineWidth = 2.5 * px;
      ctx.beginPath();
      for (const robot of robots) {
        const { x, y } = robot.drawnAt;
        const yaw = robot.pose.yaw_rad;
        ctx.moveTo(x, y);
        ctx.lineTo(x + Math.cos(yaw) * kHeadingPx * px, y - Math.sin(yaw) * kHeadingPx * px);
      }
      ctx.stroke();
    }
    if (fleet.robots.size > kMaxLabelledRobots) return;
    ctx.globalAlpha = 1;
    ctx.fillStyle = kColours.text;
    ctx.font = `${11 * px}px system-ui, sans-serif`;
    for (const robot of fleet.robots.values()) {
      if (robot.drawnAt) ctx.fillText(robot.id, robot.drawnAt.x + 9 * px, robot.drawnAt.y - 9 * px);
    }
  }

  drawGrid(t, px) {
    const ctx = this.context;
    const b = this.bounds;
    if (!b) return;
    ctx.strokeStyle = kColours.grid;
    ctx.lineWidth = px;
    ctx.beginPath();
    for (let x = Math.floor(b.minX - kMarginM); x <= b.maxX + kMarginM; ++x) {
      ctx.moveTo(t.x(x), 0);
      ctx.lineTo(t.x(x), this.canvas.height);
    }
    for (let y = Math.floor(b.minY - kMarginM); y <= b.maxY + kMarginM; ++y) {
      ctx.moveTo(0, t.y(y));
      ctx.lineTo(this.canvas.width, t.y(y));
    }
    ctx.stroke();
    // The map frame's origin and axes, so that x and y read at a glance.
    ctx.fillStyle = kColours.text;
    ctx.font = `${11 * px}px system-ui, sans-serif`;
    ctx.fillText("x →", t.x(0) + 4 * px, t.y(0) - 4 * px);
    ctx.fillText("↑ y", t.x(0) + 4 * px, t.y(0) - 18 * px);
    ctx.fillText("1 m grid, map frame", 6 * px, this.canvas.height - 6 * px);
  }

  drawLeds(t, px) {
    const ctx = this.context;
    const side = 7 * px;
    const labelled = this.leds.length <= kMaxLabelledLeds;
    ctx.font = `${10 * px}px system-ui, sans-serif`;
    for (const led of this.leds) {
      const x = t.x(led.x);
      const y = t.y(led.y);
      ctx.fillStyle = kColours.led;
      ctx.fillRect(x - side / 2, y - side / 2, side, side);
      if (!labelled) continue;
      ctx.fillStyle = kColours.text;
      ctx.fillText(`${led.id} · ${Math.round(led.frequency_hz)} Hz`, x + side, y + side * 1.5);
    }
  }

  // The covariance's ellipse, added to the current path.
  addEllipse(covariance, at, scale, px) {
    if (!covariance) return;
    const { xx, xy, yy } = covariance;
    const mean = (xx + yy) / 2;
    const spread = Math.sqrt(((xx - yy) / 2) ** 2 + xy ** 2);
    const major = mean + spread;
    const minor = mean - spread;
    if (!(major > 0) || !(minor >= 0) || !Number.isFinite(major)) return;
    const radius = (variance) => Math.max(Math.min(Math.sqrt(variance * kEllipseChi2), kMaxEllipseRadiusM) * scale, px);
    // The major axis' angle in the map frame, negated for the canvas's y.
    const rotation = -0.5 * Math.atan2(2 * xy, xx - yy);
    const rx = radius(major);
    const ctx = this.context;
    ctx.moveTo(at.x + rx * Math.cos(rotation), at.y + rx * Math.sin(rotation));
    ctx.ellipse(at.x, at.y, rx, radius(minor), rotation, 0, 2 * Math.PI);
  }
}
