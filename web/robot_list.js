// The robots as a table, one row per robot keyed by its id, refreshed a few
// times a second (not per message: text layout is what costs in a page).
// Each row carries its values as data attributes as well, so that a test
// reads them from the DOM: data-robot-id, data-state (open / left),
// data-source, data-x-m, data-y-m, data-yaw-rad, data-canvas-x and
// data-canvas-y (where the map view drew it, in canvas pixels); the
// table's data-frame is the map's redraw they were taken from (the
// canvas's data-frame), so that a test compares the two only when they match.

// Degrees in (-180, 180]: the feed's yaw is not wrapped.
function formatYaw(yawRad) {
  const degrees = Math.round(((((yawRad * 180) / Math.PI) % 360) + 540) % 360 - 180);
  // Not "-0", and 180 rather than -180.
  return String(degrees === -180 ? 180 : degrees + 0);
}

function formatAge(ageS) {
  if (ageS < 1) return `${Math.round(ageS * 1000)} ms`;
  if (ageS < 120) return `${ageS.toFixed(1)} s`;
  return `${Math.round(ageS / 60)} min`;
}

export class RobotList {
  constructor(tbody, summary) {
    this.tbody = tbody;
    this.summary = summary;
    this.rows = new Map();
  }

  rowOf(robot) {
    let row = this.rows.get(robot.id);
    if (row) return row;
    row = document.createElement("tr");
    row.dataset.robotId = robot.id;
    for (let i = 0; i < 7; ++i) row.appendChild(document.createElement("td"));
    row.cells[0].textContent = robot.id;
    this.rows.set(robot.id, row);
    return row;
  }

  // Right after the map view's redraw `frame`.
  update(fleet, nowMs, frame) {
    for (const [id, row] of this.rows) {
      if (!fleet.robots.has(id)) {
        row.remove();
        this.rows.delete(id);
      }
    }
    const ids = [...fleet.robots.keys()].sort((a, b) => a.localeCompare(b, undefined, { numeric: true }));
    let open = 0;
    let previous = null;
    for (const id of ids) {
      const robot = fleet.robots.get(id);
      const row = this.rowOf(robot);
      // In order, moving only rows that are out of place.
      const expected = previous ? previous.nextSibling : this.tbody.firstChild;
      if (expected !== row) this.tbody.insertBefore(row, expected);
      previous = row;
      if (robot.open) ++open;
      this.fill(row, robot, nowMs);
    }
    this.summary.textContent = `${ids.length} robots, ${open} connected`;
    this.tbody.dataset.frame = String(frame);
  }

  fill(row, robot, nowMs) {
    const set = (i, text) => {
      if (row.cells[i].textContent !== text) row.cells[i].textContent = text;
    };
    const data = row.dataset;
    data.state = robot.open ? "open" : "left";
    data.source = robot.source || "none";
    set(1, robot.open ? robot.source || "connected" : "left");
    if (robot.pose) {
      data.xM = robot.pose.x_m.toFixed(3);
      data.yM = robot.pose.y_m.toFixed(3);
      data.yawRad = robot.pose.yaw_rad.toFixed(3);
      set(2, `${robot.pose.x_m.toFixed(2)}, ${robot.pose.y_m.toFixed(2)}`);
      set(3, formatYaw(robot.pose.yaw_rad));
      set(6, formatAge((nowMs - robot.receivedMs) / 1000));
    } else {
      set(2, "no fix yet");
      set(3, "");
      set(6, "");
    }
    if (robot.drawnAt) {
      data.canvasX = String(robot.drawnAt.x);
      data.canvasY = String(robot.drawnAt.y);
    }
    set(4, robot.fixRate === null ? "" : `${(robot.fixRate * 100).toFixed(0)} %`);
    const latency = robot.latencyMs();
    set(5, latency === null ? "" : `${Math.round(latency)} ms`);
  }
}
