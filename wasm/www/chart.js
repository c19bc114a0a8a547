// The page's line charts, drawn by the CLI's own plotting module through the wasm module
// (tailless-chart): the same legends above the plot, colour-blind-safe colours, round
// ticks and marked events and levels as every `--svg` the CLI writes.
import { chart_svg } from "./pkg/tailless_wasm.js";

// series: [{ label, points: [[x, y], …], axis: "left" | "right", style, end }]
// axes: { x, left, right, title, events: [{ x, label }], levels: [{ y, label, axis }], sequential }
export function lineChart(host, series, axes) {
  const { x, left, right, title, events, levels, sequential } = axes;
  const spec = { x, left, right, title, events, levels, sequential, series, width: 560, height: 320 };
  host.innerHTML = chart_svg(JSON.stringify(spec));
  const svg = host.querySelector("svg");
  if (svg) {
    svg.setAttribute("role", "img");
    svg.setAttribute("aria-label", `${left} against ${x}`);
  }
}
