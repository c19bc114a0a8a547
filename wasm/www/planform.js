// The aircraft seen from above, as SVG: both wing halves from the geometry's sections,
// the packed cells as their rotated footprints, the MAC, the CG and the C-point (the
// neutral-point estimate the static margin is measured to). Body axes: x aft, y right.
const NS = "http://www.w3.org/2000/svg";

function el(name, attrs = {}, text) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

export function drawPlanform(box, p) {
  const g = p.geometry;
  const half = g.span_m / 2;
  const chord = Math.max(...g.sections.flatMap((s) => s.vertices_m.map((v) => v[0])));
  const W = 640, pad = 30;
  const k = (W - 2 * pad) / g.span_m;
  const H = chord * k + 2 * pad + 30;
  // Plan view: y to the right, x (aft) downwards.
  const X = (y) => pad + (y + half) * k;
  const Y = (x) => pad + x * k;
  const svg = el("svg", { viewBox: `0 0 ${W} ${H}`, role: "img", "aria-label": "planform with packed cells, CG and C-point" });
  for (const s of g.sections) {
    for (const side of [1, -1]) {
      const pts = s.vertices_m.map((v) => `${X(side * v[1]).toFixed(1)},${Y(v[0]).toFixed(1)}`).join(" ");
      svg.append(el("polygon", { points: pts, fill: "#eef3fb", stroke: "#1f2328", "stroke-width": 1 }));
      // Control surfaces: the aft fraction of the chord over their span.
      const [le0, te0, te1, le1] = s.vertices_m;
      for (const c of s.controls ?? []) {
        const at = (f, r) => {
          const le = [le0[0] + (le1[0] - le0[0]) * f, le0[1] + (le1[1] - le0[1]) * f];
          const te = [te0[0] + (te1[0] - te0[0]) * f, te0[1] + (te1[1] - te0[1]) * f];
          return [te[0] - (te[0] - le[0]) * r, te[1] - (te[1] - le[1]) * r, te];
        };
        const [a0, a1, ta] = at(c.span_start, c.root_chord_ratio);
        const [b0, b1, tb] = at(c.span_end, c.tip_chord_ratio);
        const q = [[a0, a1], [b0, b1], [tb[0], tb[1]], [ta[0], ta[1]]];
        svg.append(el("polygon", { points: q.map(([x, y]) => `${X(side * y).toFixed(1)},${Y(x).toFixed(1)}`).join(" "), fill: "#dbe4f0", stroke: "#57606a", "stroke-width": 0.5 }));
      }
    }
  }
  for (const c of p.cells) {
    const [a, b] = [c.axes[0], c.axes[1]];
    const [h0, h1] = [c.dims_m[0] / 2, c.dims_m[1] / 2];
    const corners = [[1, 1], [1, -1], [-1, -1], [-1, 1]].map(([s0, s1]) => [
      c.center_m[0] + s0 * h0 * a[0] + s1 * h1 * b[0],
      c.center_m[1] + s0 * h0 * a[1] + s1 * h1 * b[1],
    ]);
    svg.append(el("polygon", { class: "cell", points: corners.map(([x, y]) => `${X(y).toFixed(1)},${Y(x).toFixed(1)}`).join(" "), fill: "#f5c542", stroke: "#9a6700", "stroke-width": 0.6 }));
  }
  // The MAC, at its spanwise station on both sides.
  for (const side of [1, -1]) {
    svg.append(el("line", { x1: X(side * g.mac_y_m), x2: X(side * g.mac_y_m), y1: Y(g.mac_le_x_m), y2: Y(g.mac_le_x_m + g.mac_m), stroke: "#8250df", "stroke-width": 1.5 }));
  }
  // The CG and the C-point lie a few pixels apart: one label on each side of the centre
  // line, each with a white halo, so neither sits on the other's mark.
  const mark = (x, color, label, side) => {
    svg.append(el("line", { x1: X(-0.12), x2: X(0.12), y1: Y(x), y2: Y(x), stroke: color, "stroke-width": 2 }));
    svg.append(el("circle", { cx: X(0), cy: Y(x), r: 4, fill: color }));
    svg.append(el("text", { x: X(side * 0.14), y: Y(x) + 4, "font-size": 11, fill: color, "text-anchor": side < 0 ? "end" : "start",
      stroke: "#fff", "stroke-width": 3, "paint-order": "stroke" }, label));
  };
  mark(p.cg_m[0], "#D55E00", `CG ${(p.cg_m[0] * 1000).toFixed(0)} mm`, -1);
  mark(g.c_point_x_m, "#009E73", `C-point ${(g.c_point_x_m * 1000).toFixed(0)} mm (static margin ${(100 * p.static_margin_to_c_point).toFixed(1)} % MAC)`, 1);
  svg.append(el("text", { x: pad, y: H - 8, "font-size": 11, fill: "#57606a" },
    `span ${g.span_m.toFixed(3)} m, area ${g.area_m2.toFixed(3)} m², MAC ${g.mac_m.toFixed(3)} m (purple); ${p.cells.length} cells (yellow), ${p.mass_kg.toFixed(3)} kg`));
  box.replaceChildren(svg);
}
