// Expressions evaluated in the web map's page (web/robot_list.js documents
// the rows' data attributes), shared by the browser test and the benchmark.

// Around where a robot was drawn, a pixel of its colour is looked for
// (antialiased edges, another robot drawn over its centre).
const kSearchRadiusPx = 3;
// Animation frames waited for a redraw that refreshed the table too.
const kMaxFramesToMatch = 600;
// web/map_view.js's colours of a robot by source.
const kSourceColours = { vlp: [31, 111, 181], odometry: [224, 123, 0] };
// Summed channel distance within which a pixel is the robot's (antialiasing, fading).
const kColourTolerance = 40;

export const kStatus = `document.getElementById("status").textContent`;

export function login(credential) {
  return `(() => {
    document.getElementById("credential").value = ${JSON.stringify(credential)};
    document.getElementById("login").requestSubmit();
  })()`;
}

// Each listed robot's DOM values.
export const kReadRows = `(() => [...document.querySelectorAll("#robot-rows tr")].map((r) => ({
  id: r.dataset.robotId, state: r.dataset.state, source: r.dataset.source,
  x: r.dataset.xM === undefined ? null : Number(r.dataset.xM),
  y: r.dataset.yM === undefined ? null : Number(r.dataset.yM),
  cx: r.dataset.canvasX === undefined ? null : Number(r.dataset.canvasX),
  cy: r.dataset.canvasY === undefined ? null : Number(r.dataset.canvasY),
})))()`;

// True once every robot of `ids` is listed, connected, with a position, and drawn.
export function allListed(ids) {
  return `(() => {
    const rows = ${kReadRows};
    const want = ${JSON.stringify(ids)};
    return want.every((id) => rows.some((r) => r.id === id && r.state === "open" && r.x !== null && r.cx !== null));
  })()`;
}

// For each listed robot, whether a pixel of its source's colour lies near
// where it was drawn on the canvas. Looked at in an animation frame in
// which the table was refreshed from the canvas's redraw (their data-frame
// match), so that both show the same moment however fast robots move.
export const kDrawnCheck = `new Promise((resolve, reject) => {
  const colours = ${JSON.stringify(kSourceColours)};
  const canvas = document.getElementById("map");
  const table = document.getElementById("robot-rows");
  const check = () => {
    const image = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height);
    const near = (x, y, [r, g, b]) => {
      for (let dy = -${kSearchRadiusPx}; dy <= ${kSearchRadiusPx}; ++dy) {
        for (let dx = -${kSearchRadiusPx}; dx <= ${kSearchRadiusPx}; ++dx) {
          const px = x + dx, py = y + dy;
          if (px < 0 || py < 0 || px >= image.width || py >= image.height) continue;
          const i = 4 * (py * image.width + px);
          const d = Math.abs(image.data[i] - r) + Math.abs(image.data[i + 1] - g) + Math.abs(image.data[i + 2] - b);
          if (d < ${kColourTolerance}) return true;
        }
      }
      return false;
    };
    return [...table.querySelectorAll("tr")].map((r) => ({
      id: r.dataset.robotId,
      drawn: r.dataset.canvasX !== undefined && colours[r.dataset.source] !== undefined &&
        near(Number(r.dataset.canvasX), Number(r.dataset.canvasY), colours[r.dataset.source]),
    }));
  };
  let frames = 0;
  const wait = () => {
    if (table.dataset.frame !== undefined && table.dataset.frame === canvas.dataset.frame) resolve(check());
    else if (++frames > ${kMaxFramesToMatch}) reject(new Error("the table never matched the canvas's redraw"));
    else requestAnimationFrame(wait);
  };
  requestAnimationFrame(wait);
})`;

// The ids of `ids` that are not drawn.
export async function notDrawn(page, ids) {
  const drawn = await page.evaluate(kDrawnCheck);
  return ids.filter((id) => !drawn.some((d) => d.id === id && d.drawn));
}
