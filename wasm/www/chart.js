// Small SVG line charts: a left and an optional right axis, a legend, nothing fetched.
// Own code rather than a charting library: six charts of a few lines each need no more,
// and the page stays plain static files with no build step or vendored bundle.

const NS = "http://www.w3.org/2000/svg";
const COLORS = ["#1f6feb", "#d1242f", "#1a7f37", "#9a6700", "#8250df", "#57606a"];

function el(name, attrs = {}, text) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

// Round step for about `n` ticks over [lo, hi].
function ticks(lo, hi, n = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(+t.toPrecision(12));
  return out;
}

function range(series) {
  let lo = Infinity, hi = -Infinity;
  for (const s of series) for (const [, y] of s.points) if (Number.isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
  if (!(hi > lo)) { lo = (Number.isFinite(lo) ? lo : 0) - 1; hi = lo + 2; }
  const pad = (hi - lo) * 0.05;
  return [lo - pad, hi + pad];
}

// series: [{ label, points: [[x, y], …], axis: "left" | "right" }]
export function lineChart(host, series, { x: xLabel, left: leftLabel, right: rightLabel }) {
  const W = 560, H = 300, m = { l: 58, r: rightLabel ? 58 : 16, t: 12, b: 44 };
  const svg = el("svg", { viewBox: `0 0 ${W} ${H}`, role: "img", "aria-label": `${leftLabel} against ${xLabel}` });
  const xs = series.flatMap((s) => s.points.map((p) => p[0])).filter(Number.isFinite);
  const [x0, x1] = xs.length ? [Math.min(...xs), Math.max(...xs)] : [0, 1];
  const left = range(series.filter((s) => s.axis !== "right"));
  const right = range(series.filter((s) => s.axis === "right"));
  const px = (x) => m.l + ((x - x0) / (x1 - x0 || 1)) * (W - m.l - m.r);
  const py = ([lo, hi], y) => H - m.b - ((y - lo) / (hi - lo)) * (H - m.t - m.b);
  const g = el("g", { class: "axes" });
  for (const t of ticks(x0, x1)) {
    g.append(el("line", { x1: px(t), x2: px(t), y1: m.t, y2: H - m.b, class: "grid" }));
    g.append(el("text", { x: px(t), y: H - m.b + 16, "text-anchor": "middle" }, String(t)));
  }
  for (const t of ticks(...left)) {
    g.append(el("line", { x1: m.l, x2: W - m.r, y1: py(left, t), y2: py(left, t), class: "grid" }));
    g.append(el("text", { x: m.l - 6, y: py(left, t) + 4, "text-anchor": "end" }, String(t)));
  }
  if (rightLabel) for (const t of ticks(...right)) {
    g.append(el("text", { x: W - m.r + 6, y: py(right, t) + 4 }, String(t)));
  }
  g.append(el("text", { x: (m.l + W - m.r) / 2, y: H - 6, "text-anchor": "middle", class: "label" }, xLabel));
  g.append(el("text", { x: 14, y: (m.t + H - m.b) / 2, transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})`, "text-anchor": "middle", class: "label" }, leftLabel));
  if (rightLabel) g.append(el("text", { x: W - 10, y: (m.t + H - m.b) / 2, transform: `rotate(90 ${W - 10} ${(m.t + H - m.b) / 2})`, "text-anchor": "middle", class: "label" }, rightLabel));
  svg.append(g);
  series.forEach((s, k) => {
    const r = s.axis === "right" ? right : left;
    const d = s.points.filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y))
      .map(([x, y], i) => `${i ? "L" : "M"}${px(x).toFixed(1)},${py(r, y).toFixed(1)}`).join("");
    svg.append(el("path", { d, fill: "none", stroke: COLORS[k % COLORS.length], "stroke-width": 2, "stroke-dasharray": s.axis === "right" ? "6 3" : "none" }));
    svg.append(el("text", { x: m.l + 8, y: m.t + 14 + 15 * k, fill: COLORS[k % COLORS.length], class: "legend" }, s.label + (s.axis === "right" ? " (right)" : "")));
  });
  host.replaceChildren(svg);
}
