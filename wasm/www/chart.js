// The page's line charts, drawn by the CLI's own plotting module through its wasm module
// (tailless-chart, in tailless_wasm_charts: fetched beside the first module, so the first
// result does not wait on it): the same legends above the plot, colour-blind-safe colours,
// round ticks and marked events and levels as every `--svg` the CLI writes.
// Resolves when the charts' module is ready; lineChart may be called after that. Started
// by the first call (after the first result), so the first module compiles alone.
let charts = null;
let ready = null;
export const chartsReady = () => (ready ??= import("./pkg/tailless_wasm_charts.js").then(async (m) => {
  await m.default();
  charts = m;
}));

// series: [{ label, points: [[x, y], …], axis: "left" | "right", style, end }]
// axes: { x, left, right, title, events: [{ x, label }], levels: [{ y, label, axis }], sequential }
export function lineChart(host, series, axes) {
  const { x, left, right, title, events, levels, sequential } = axes;
  const spec = { x, left, right, title, events, levels, sequential, series, width: 560, height: 320 };
  host.innerHTML = charts.chart_svg(JSON.stringify(spec));
  const svg = host.querySelector("svg");
  if (svg) {
    svg.setAttribute("role", "img");
    svg.setAttribute("aria-label", `${left} against ${x}`);
  }
}
