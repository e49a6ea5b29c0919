// Two small live charts (uPlot): the fleet's fixes per second by source,
// and the feed's latency (p50, p99 of each second's positions).

import uPlot from "./vendor/uplot/uPlot.esm.js";

// Seconds shown.
const kWindowS = 120;
const kHeightPx = 150;

function chart(target, title, series, width) {
  const options = {
    title,
    width,
    height: kHeightPx,
    scales: { x: { time: true }, y: { range: (u, min, max) => [0, Math.max(1, max * 1.1)] } },
    series: [{}, ...series],
    legend: { live: false },
    cursor: { show: false },
  };
  return new uPlot(options, [[], ...series.map(() => [])], target);
}

export class FleetCharts {
  constructor(fixesTarget, latencyTarget) {
    const width = Math.max(200, fixesTarget.clientWidth || 400);
    this.times = [];
    this.vlp = [];
    this.odometry = [];
    this.p50 = [];
    this.p99 = [];
    this.fixes = chart(fixesTarget, "fixes / s", [
      { label: "VLP", stroke: "#1f6fb5", width: 1.5 },
      { label: "odometry", stroke: "#e07b00", width: 1.5 },
    ], width);
    this.latency = chart(latencyTarget, "feed latency (ms)", [
      { label: "p50", stroke: "#2b8a3e", width: 1.5 },
      { label: "p99", stroke: "#b00020", width: 1.5 },
    ], width);
  }

  // One second's counts (Fleet.takeSecond) at unix time `nowS`.
  push(nowS, second) {
    this.times.push(nowS);
    this.vlp.push(second.vlp);
    this.odometry.push(second.odometry);
    this.p50.push(second.latencyP50Ms);
    this.p99.push(second.latencyP99Ms);
    for (const values of [this.times, this.vlp, this.odometry, this.p50, this.p99]) {
      if (values.length > kWindowS) values.shift();
    }
    this.fixes.setData([this.times, this.vlp, this.odometry]);
    this.latency.setData([this.times, this.p50, this.p99]);
  }
}
