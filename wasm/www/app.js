// The calculator page: the core (wasm) on the ITU example at load, every input re-run on
// change, the state in the URL and in local storage. Three modules: the first (the
// bundle, headline, propulsion, performance, the cell's curves, the mission runner)
// gives the first result; the charts' comes beside it (chart.js); the second, the file
// formats and the propeller solver, is fetched the first time a file is read, a drive
// or propeller made or a mission file changed (tools()).
import init, { Calculator, initSync, itu_mission_bundle } from "./pkg/tailless_wasm.js";
// The charts and the planform drawing come after the first result (dynamic imports).
let lineChart = null;
let drawPlanform = null;
let pictures = null;
const picturesReady = () => (pictures ??= Promise.all([import("./chart.js"), import("./planform.js")]).then(async ([c, p]) => {
  await c.chartsReady();
  lineChart = c.lineChart;
  drawPlanform = p.drawPlanform;
}));

const $ = (id) => document.getElementById(id);
// Units as a designer types them, to SI.
const TO_SI = {
  N: 1, lbf: 4.448_221_615_260_5, gf: 0.009_806_65,
  "m/s": 1, "ft/s": 0.3048, kt: 1852 / 3600, "km/h": 1 / 3.6,
  m: 1, ft: 0.3048, Ah: 1, mAh: 0.001, in: 0.0254, mm: 0.001,
  g: 0.001, kg: 1, oz: 0.028_349_523_125, lb: 0.453_592_37,
};
const temperatureK = (v, unit) => (unit === "°F" ? (v - 32) / 1.8 : v) + 273.15;

let calc;
// The bundle flown (the ITU example's, fetched, or the user's), for the second module to
// rebuild from; the ITU example's bundle, mission file and planform, fetched at load.
let bundleBytes = null;
let bundleName = "";
let itu = null;
let lastPoint = null;
let lastMission = null;
let lastMap = null;

// A number typed in a field, or the reason it is not one (shown at the field).
function number(form, name) {
  const raw = form.elements[name].value.trim();
  const v = Number(raw);
  if (raw === "" || !Number.isFinite(v)) throw new Error(`${name}: '${raw}' is not a number`);
  return v;
}
const si = (form, name) => number(form, name) * TO_SI[form.elements[`${name}_unit`].value];

function show(id, e) {
  $(id).textContent = e ? String(e.message ?? e) : "";
}

function table(id, rows) {
  $(id).replaceChildren(...rows.map(([k, v]) => {
    const tr = document.createElement("tr");
    const th = document.createElement("th");
    const td = document.createElement("td");
    th.textContent = k;
    td.textContent = typeof v === "number" ? fmt(v) : v ?? "—";
    tr.append(th, td);
    return tr;
  }));
}

// A number as a person reads it: four significant figures, whole numbers from 1000 up
// (16697 s, not 1.670e+4 s).
function fmt(v) {
  if (!Number.isFinite(v)) return String(v);
  if (Math.abs(v) >= 1000) return String(Math.round(v));
  return String(+v.toPrecision(4));
}

function listInto(id, lines) {
  $(id).replaceChildren(...lines.map((t) => {
    const li = document.createElement("li");
    li.textContent = t;
    return li;
  }));
}

function download(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function where() {
  const f = $("point-form");
  return {
    airspeed: si(f, "airspeed"),
    altitude: si(f, "altitude"),
    used: si(f, "used"),
    offset: number(f, "offset"),
  };
}

// The second module, once: its functions and a workshop on the bundle flown, which hands
// back what it makes (a drive, a propeller map) as a bundle for the first module to fly.
let toolsModule = null;
let workshop = null;
async function tools() {
  if (!toolsModule) {
    const m = await import("./pkg/tailless_wasm_tools.js");
    await m.default();
    toolsModule = m;
  }
  if (!workshop) workshop = new toolsModule.Workshop(bundleBytes, bundleName);
  return toolsModule;
}
// What the workshop made: flown from now on; returns its report (parsed) and the headline.
function adopt(made) {
  const report = JSON.parse(made.json);
  const bundle = made.bundle;
  made.free();
  const h = JSON.parse(bundle ? calc.set_vehicle(bundle) : calc.reset_vehicle());
  return { report, headline: h };
}
// A bundle flown from now on (the ITU example's or the user's): a new workshop for it.
function flyBundle(bytes, name) {
  bundleBytes = bytes;
  bundleName = name;
  workshop?.free();
  workshop = null;
}

function headline() {
  const h = JSON.parse(calc.headline());
  // The planform is the aircraft file's, not the bundle's: drawn for the example only.
  if (h.name === "itu-tailless") {
    // Drawn once the example's planform has come (just after the first result).
    if (itu.planform && drawPlanform) drawPlanform($("planform"), itu.planform);
    $("planform-caption").textContent = "The planform from above: packed cells, CG and C-point (x aft, down the page)";
  } else {
    $("planform").replaceChildren();
    $("planform-caption").textContent = `${h.name} carries no planform (a bundle holds the flight model, not the aircraft file's geometry).`;
  }
  table("headline", [
    ["name", h.name], ["mass (kg)", h.mass_kg], ["span (m)", h.span_m],
    ["reference area (m²)", h.reference_area_m2], ["MAC (m)", h.mac_m], ["aspect ratio", h.aspect_ratio],
    ["pack", `${h.pack.series}S${h.pack.parallel}P, ${h.pack.cell_capacity_ah} Ah cells, cutoff ${h.pack.cell_cutoff_v} V`],
    ["motor", `${h.drive.motor_kv_rpm_per_v.toFixed(0)} Kv, ${h.drive.motor_max_current_a} A max; ESC ${h.drive.esc_max_current_a} A`],
    ["propeller", `${(h.drive.propeller_diameter_m / 0.0254).toFixed(1)} in, map ${h.drive.propeller_rpm_range[0]}–${h.drive.propeller_rpm_range[1]} RPM`],
    ["static thrust, full throttle (N)", h.static_full_throttle.thrust_n ?? h.static_full_throttle.error],
    ["  its pack current (A), RPM", h.static_full_throttle.pack_current_a !== undefined ? `${+h.static_full_throttle.pack_current_a.toFixed(2)} A, ${h.static_full_throttle.prop_rpm.toFixed(0)} RPM${h.static_full_throttle.warnings.length ? ` — ${h.static_full_throttle.warnings.join("; ")}` : ""}` : "—"],
    ["stall, sea level (m/s)", h.sea_level.stall_speed_m_s], ["max level speed (m/s)", h.sea_level.max_speed_m_s],
    ["max rate of climb (m/s)", h.sea_level.max_rate_of_climb_m_s],
  ]);
}

function point() {
  const f = $("point-form");
  show("point-error");
  $("point-warnings").replaceChildren();
  try {
    const w = where();
    const mode = f.elements.mode.value;
    const json = mode === "thrust"
      ? calc.at_thrust(si(f, "thrust"), w.airspeed, w.altitude, w.offset, w.used)
      : calc.at_throttle(number(f, "throttle"), w.airspeed, w.altitude, w.offset, w.used);
    lastPoint = JSON.parse(json);
    $("point-result").dataset.json = json;
    const p = lastPoint;
    table("point-result", [
      ["thrust (N)", p.thrust_n], ["throttle", p.throttle], ["pack current (A)", p.pack_current_a],
      ["pack voltage (V)", p.pack_voltage_v], ["cell voltage (V)", p.cell_voltage_v],
      ["motor current (A)", p.motor_current_a], ["motor RPM", p.motor_rpm], ["propeller RPM", p.prop_rpm],
      ["advance ratio", p.advance_ratio], ["propeller efficiency", p.prop_efficiency],
      ["motor efficiency", p.motor_efficiency], ["ESC efficiency", p.esc_efficiency],
      ["electrical power (W)", p.electrical_power_w], ["shaft power (W)", p.shaft_power_w],
    ]);
    listInto("point-warnings", p.warnings);
  } catch (e) {
    lastPoint = null;
    $("point-result").replaceChildren();
    delete $("point-result").dataset.json;
    show("point-error", e);
  }
}

function performancePoint() {
  const f = $("perf-form");
  show("perf-error");
  try {
    const w = where();
    const json = calc.performance(number(f, "perf_throttle"), si(f, "climb_speed"), w.altitude, w.offset);
    $("perf-result").dataset.json = json;
    const p = JSON.parse(json);
    table("perf-result", [
      ["max level speed (m/s)", p.max_speed.max_speed_m_s ?? p.max_speed.error], ["drag there (N)", p.max_speed.drag_n],
      ["stall speed (m/s)", p.stall.stall_speed_m_s], ["CLmax", p.stall.clmax],
      ["minimum-power speed (m/s)", p.stall.min_power_speed_m_s], ["minimum-thrust speed (m/s)", p.stall.min_thrust_speed_m_s],
      ["rate of climb (m/s)", p.climb.rate_of_climb_m_s ?? p.climb.error], ["climb angle (deg)", p.climb.gamma_deg],
      ["climb pack current (A)", p.climb.pack_current_a],
      ["service ceiling (m)", p.ceiling.ceiling_m ?? p.ceiling.error],
      ["Breguet endurance (min)", p.breguet.endurance_s !== undefined ? p.breguet.endurance_s / 60 : p.breguet.error],
      ["Breguet range (km)", p.breguet.range_m !== undefined ? p.breguet.range_m / 1000 : p.breguet.error],
    ]);
  } catch (e) {
    $("perf-result").replaceChildren();
    delete $("perf-result").dataset.json;
    show("perf-error", e);
  }
}

function curves() {
  try {
    const w = where();
    const speeds = Array.from({ length: 31 }, (_, k) => 8 + k);
    const t = JSON.parse(calc.thrust_curve(1.0, new Float64Array(speeds), w.altitude)).curve;
    lineChart($("thrust-chart"), [
      { label: "required", points: t.map((p) => [p.airspeed_m_s, p.thrust_required_n ?? NaN]) },
      { label: "available, full throttle", points: t.map((p) => [p.airspeed_m_s, p.thrust_available_n ?? NaN]) },
    ], { x: "airspeed (m/s)", left: "thrust (N)" });
    // 0.05..1:0.05 as the CLI's ranges make it (a + step·k), so the values are its own.
    const throttles = Array.from({ length: 20 }, (_, k) => 0.05 + 0.05 * k);
    const sweepJson = calc.sweep(false, w.airspeed, new Float64Array(throttles), w.altitude, w.used);
    $("throttle-chart").dataset.json = sweepJson;
    const s = JSON.parse(sweepJson).points;
    lineChart($("throttle-chart"), [
      { label: "pack current (A)", points: s.map((p) => [p.throttle, p.pack_current_a]) },
      { label: "propeller × motor efficiency", points: s.map((p) => [p.throttle, p.prop_efficiency * p.motor_efficiency]), axis: "right" },
    ], { x: "throttle", left: "current (A)", right: "efficiency" });
  } catch (e) {
    show("point-error", e);
  }
}

function battery() {
  const f = $("battery-form");
  show("battery-error");
  try {
    const currents = f.elements.currents.value.split(",").map((s) => s.trim()).filter(Boolean).map(Number);
    if (!currents.length || currents.some((c) => !Number.isFinite(c))) throw new Error(`currents: '${f.elements.currents.value}' is not a list of numbers`);
    const tk = temperatureK(number(f, "temperature"), f.elements.temperature_unit.value);
    const fromSoc = number(f, "from_soc");
    if (!(fromSoc >= 0 && fromSoc <= 100)) throw new Error(`from charge: ${f.elements.from_soc.value} % is outside 0 to 100 %`);
    const cutJson = calc.charge_to_cutoff(new Float64Array(currents), tk, fromSoc / 100);
    $("cutoff-result").dataset.json = cutJson;
    const cut = JSON.parse(cutJson);
    const model = cut.model === "ecm" ? "the cell's equivalent circuit" : "the Tremblay cell";
    $("cutoff-title").textContent = `Charge to cutoff from ${fmt(fromSoc)} % (${model})`;
    table("cutoff-result", cut.answers.map((a) => [
      `${fmt(a.current_a)} A at ${fmt(a.temperature_c)} °C`,
      `${a.charge_ah.toFixed(3)} A·h, ${a.energy_wh.toFixed(2)} W·h, ${fmt(a.time_s / 60)} min${a.note ? ` (${a.note})` : ""}`,
    ]));
    const dischargeJson = calc.discharge(new Float64Array(currents), tk);
    $("discharge-chart").dataset.json = dischargeJson;
    const d = JSON.parse(dischargeJson);
    const cutoff = JSON.parse(calc.headline()).pack.cell_cutoff_v;
    lineChart($("discharge-chart"), d.curves.map((c) => ({
      label: `${c.current_a} A: ${c.capacity_to_cutoff_ah.toFixed(3)} Ah`,
      points: c.capacity_ah.map((q, i) => [q, c.voltage_v[i]]),
    })), { x: "capacity used (A·h)", left: "cell voltage (V)", levels: [{ y: cutoff, label: `cutoff ${cutoff} V` }], sequential: true });
  } catch (e) {
    $("discharge-chart").replaceChildren();
    $("cutoff-result").replaceChildren();
    show("battery-error", e);
  }
}

// A log through the estimators: the file kept so that a change of cell replays it.
let replayFile = null;

async function replayLog() {
  show("replay-error");
  if (!replayFile) return;
  const f = $("replay-form");
  try {
    const bytes = new Uint8Array(await replayFile.arrayBuffer());
    await tools();
    const json = workshop.replay(bytes, replayFile.name, f.elements.cell.value,
      Math.max(0, Math.round(number(f, "series"))), Math.max(0, Math.round(number(f, "parallel"))));
    $("replay-chart").dataset.json = json;
    const r = JSON.parse(json);
    const names = ["tailless", "px4", "ardupilot"];
    const pct = (x) => (Number.isFinite(x) ? `${x.toFixed(1)} %` : "—");
    const rows = [
      ["log", `${r.log}: ${r.samples} samples over ${(r.duration_s / 60).toFixed(1)} min, ${r.series}S${r.parallel}P of ${r.cell}`],
      ["runs to empty", r.runs_to_empty ? "yes: scored at 20, 40, 60, 80 % of its charge" : "no: not scored"],
    ];
    for (const n of names) {
      const sc = r.scores[n];
      const end = r.at_end[n];
      const left = end.remaining_s === null ? "—" : `${(end.remaining_s / 60).toFixed(1)} min`;
      rows.push([n, (sc ? `remaining charge: mean |error| ${pct(sc.mean_abs_charge_error_pct)} of the pack, worst ${pct(sc.worst_abs_charge_error_pct)}; remaining time: mean |error| ${pct(sc.mean_abs_time_error_pct)}, worst ${pct(sc.worst_abs_time_error_pct)} (${sc.load_model}); ` : "")
        + `at the end ${(100 * end.state_of_charge).toFixed(1)} %, ${end.remaining_ah.toFixed(3)} A·h`
        + (end.remaining_wh === undefined ? "" : `, ${end.remaining_wh.toFixed(2)} W·h`) + `, ${left}`]);
    }
    if (r.loiter_remaining_s !== null && r.loiter_remaining_s !== undefined) rows.push(["loiter left at the end", `${(r.loiter_remaining_s / 60).toFixed(1)} min (the vehicle's tables)`]);
    const h = r.health;
    const spans = h.model_mismatch.map((m) => `from ${(m.from_s / 60).toFixed(1)} min (${(100 * m.from_discharged_fraction).toFixed(0)} % of the charge)`);
    rows.push(["health", (spans.length ? `MODEL MISMATCH ${spans.join(", ")}: the cell file and the pack disagree; counting the current alone. ` : "the model fits the pack. ")
      + `Innovation ratio at most ${h.worst_innovation_ratio.toFixed(2)} (about 1 when it fits; limit ${h.limit.toFixed(1)})`]);
    rows.push(["samples flagged", String(r.flagged_samples)]);
    table("replay-result", rows);
    const c = r.chart;
    // The autopilots' methods pale, under ours: what it is read against.
    const series = names.map((n) => ({ label: n, points: c.time_min.map((t, i) => [t, c[n][i]]), style: n === "tailless" ? "line" : "faint" })).reverse();
    if (r.runs_to_empty) series.push({ label: "true (the log's end)", points: c.time_min.map((t, i) => [t, c.truth[i] ?? NaN]), style: "dashed" });
    $("replay-out").hidden = false;
    lineChart($("replay-chart"), series, { x: "time (min)", left: "remaining time (min)" });
  } catch (e) {
    $("replay-chart").replaceChildren();
    $("replay-out").hidden = true;
    delete $("replay-chart").dataset.json;
    table("replay-result", []);
    show("replay-error", e);
  }
}

function replayCsv() {
  const json = $("replay-chart").dataset.json;
  if (!json) return;
  const c = JSON.parse(json).chart;
  const head = "time_min,tailless_remaining_min,px4_remaining_min,ardupilot_remaining_min,true_remaining_min";
  const lines = c.time_min.map((t, i) => [t, c.tailless[i], c.px4[i], c.ardupilot[i], c.truth[i] ?? ""].join(","));
  download("replay.csv", [head, ...lines].join("\n") + "\n", "text/csv");
}

// The mission built in the page: segments in order, each its kind's fields (the mission
// file's names and defaults), written as a mission file for the core to parse.
const SEGMENT_FIELDS = {
  launch: [["energy", "380 J"], ["angle", "10 deg"], ["throttle", "1.0"], ["max_sink", "3 m"]],
  takeoff: [["throttle", "1.0"], ["obstacle", "10.7 m"]],
  climb: [["to_altitude", "1000 ft"], ["speed", "55 ft/s"], ["throttle", "0.8"]],
  accelerate: [["to_speed", "20 m/s"], ["throttle", "1.0"]],
  turn: [["angle", "360 deg"], ["speed", "65 ft/s"], ["load_factor", "1.2"]],
  cruise: [["distance", "10 km"], ["speed", "65 ft/s"]],
  loiter: [["duration", "30 min"], ["speed", "65 ft/s"]],
  loiter_until_discharged: [["speed", "65 ft/s"], ["cutoff_multiple", "1.05"], ["max_duration", "10 h"]],
  glide: [["to_altitude", "0 m"], ["speed", "min_power"]],
  landing: [["braking_friction", "0.3"]],
};
const NUMERIC = new Set(["throttle", "load_factor", "cutoff_multiple", "braking_friction", "ground_cl", "rolling_friction"]);
function segmentRow(kind, values = {}) {
  const row = document.createElement("div");
  row.className = "segment grid";
  const select = document.createElement("select");
  select.className = "segment-kind";
  for (const k of Object.keys(SEGMENT_FIELDS)) select.append(new Option(k.replaceAll("_", " "), k, false, k === kind));
  const remove = document.createElement("button");
  remove.type = "button";
  remove.textContent = "remove";
  remove.addEventListener("click", () => row.remove());
  const fields = document.createElement("span");
  fields.className = "segment-fields";
  const fill = () => {
    fields.replaceChildren(...SEGMENT_FIELDS[select.value].map(([name, def]) => {
      const label = document.createElement("label");
      const input = document.createElement("input");
      input.dataset.field = name;
      input.value = values[name] ?? def;
      label.append(`${name.replaceAll("_", " ")} `, input);
      return label;
    }));
  };
  select.addEventListener("change", () => { values = {}; fill(); });
  fill();
  const label = document.createElement("label");
  label.append("kind ", select);
  row.append(label, fields, remove);
  return row;
}
function builtMissionToml() {
  const q = (v) => `"${v.replaceAll("\\", "").replaceAll('"', "")}"`;
  const parts = ["[settings]", 'start_altitude = "0 m"', ""];
  for (const row of $("mission-builder").querySelectorAll(".segment")) {
    parts.push("[[segment]]", `kind = "${row.querySelector(".segment-kind").value}"`);
    for (const input of row.querySelectorAll("input")) {
      const v = input.value.trim();
      if (v === "") continue;
      const name = input.dataset.field;
      parts.push(`${name} = ${NUMERIC.has(name) && Number.isFinite(Number(v)) ? Number(v) : q(v)}`);
    }
    parts.push("");
  }
  return parts.join("\n");
}
function defaultBuilder() {
  $("mission-builder").replaceChildren(
    segmentRow("launch"),
    segmentRow("climb"),
    segmentRow("loiter_until_discharged"),
  );
}

// The mission through the core's resumable runner: a few steps at a time, at most ~8 ms
// a frame, drawn as it goes; a new run (an input changed) drops the one in flight.
let flightToken = 0;
async function mission() {
  show("mission-error");
  const token = ++flightToken;
  let flight;
  try {
    // The example's mission is the first module's own; another is read by the second.
    const text = $("mission-toml").value;
    const bundle = text === itu.mission ? itu_mission_bundle() : (await tools()).mission_bundle(text);
    if (token !== flightToken) return;
    flight = calc.start_mission(bundle);
  } catch (e) {
    lastMission = null;
    show("mission-error", e);
    return;
  }
  let computeMs = 0;
  const frame = () => {
    if (token !== flightToken) { flight.free(); return; }
    const t0 = performance.now();
    let p;
    let json;
    try {
      do p = JSON.parse(flight.advance(25)); while (!p.finished && performance.now() - t0 < 8);
      json = flight.result();
    } catch (e) {
      flight.free();
      lastMission = null;
      show("mission-error", e);
      return;
    }
    computeMs += performance.now() - t0;
    $("mission-progress").max = p.segments;
    $("mission-progress").value = p.finished ? p.segments : p.segment;
    $("mission-progress-text").textContent = p.finished
      ? `flown: ${p.steps} steps`
      : `segment ${p.segment + 1} of ${p.segments}, ${(p.time_s / 60).toFixed(1)} min, ${p.steps} steps`;
    drawMission(JSON.parse(json), json, computeMs, p.finished);
    if (p.finished) flight.free();
    else requestAnimationFrame(frame);
  };
  frame();
}

function drawMission(m, json, ms, finished) {
  lastMission = finished ? m : null;
  const el = $("mission-summary");
  if (finished) {
    el.dataset.json = json;
    el.dataset.ms = ms.toFixed(2);
  } else {
    delete el.dataset.json;
  }
  table("mission-summary", [
    ["endurance (s)", m.total_time_s], ["endurance (min)", m.total_time_s / 60], ["energy (Wh)", m.energy_wh],
    ["min cell voltage (V)", m.min_cell_voltage_v], ["max pack current (A)", m.max_pack_current_a],
    ["time to climb (s)", m.time_to_climb_s], ["steps", m.steps], ["computed in (ms)", ms],
    ...m.segments.map((s) => [`${s.kind} → ${s.end_reason}`, `${s.duration_s.toFixed(1)} s, ${(s.distance_m / 1000).toFixed(2)} km, ${s.energy_wh.toFixed(1)} Wh`]),
  ]);
  const ser = m.series;
  const at = (col) => ser.time_s.map((t, i) => [t / 60, ser[col][i]]);
  // Each segment's start marked and named on every chart; the cells' cutoff on the voltage.
  let t = 0;
  const events = m.segments.map((s) => { const e = { x: t / 60, label: s.kind }; t += s.duration_s; return e; });
  const cutoff = JSON.parse(calc.headline()).pack.cell_cutoff_v;
  lineChart($("altitude-chart"), [
    { label: "altitude (m)", points: at("altitude_m") },
    { label: "airspeed (m/s)", points: at("airspeed_m_s"), axis: "right" },
  ], { x: "time (min)", left: "altitude (m)", right: "airspeed (m/s)", events });
  lineChart($("voltage-chart"), [
    { label: "cell voltage (V)", points: ser.cell_voltage_dense.time_s.map((t, i) => [t / 60, ser.cell_voltage_dense.cell_voltage_v[i]]) },
    { label: "pack current (A)", points: at("pack_current_a"), axis: "right" },
  ], { x: "time (min)", left: "cell voltage (V)", right: "current (A)", events, levels: [{ y: cutoff, label: `cutoff ${cutoff} V` }] });
  lineChart($("capacity-chart"), [
    { label: "capacity used (A·h)", points: at("capacity_used_ah") },
    { label: "throttle", points: at("throttle"), axis: "right" },
  ], { x: "time (min)", left: "capacity used (A·h)", right: "throttle", events });
}

// A cell typed in: one field per parameter of a cell file's [params], named by its unit
// suffix; the capacity in mAh or Ah.
const CELL_UNITS = [["_wh_per_kg", "W·h/kg"], ["_ah_per_k", "A·h/K"], ["_v_per_ah", "V/(A·h)"], ["_per_ah", "1/(A·h)"],
  ["_per_h", "1/h"], ["_ohm", "Ω"], ["_ah", "A·h"], ["_kg", "kg"], ["_v", "V"], ["_k", "K"], ["_h", "h"]];
async function cellFields(name) {
  const params = JSON.parse((await tools()).builtin_cell_json(name)).params;
  const box = $("cell-params");
  box.replaceChildren(box.querySelector("legend") ?? document.createElement("legend"));
  for (const [k, v] of Object.entries(params)) {
    const label = document.createElement("label");
    const input = document.createElement("input");
    input.name = `cp_${k}`;
    input.inputMode = "decimal";
    const unit = document.createElement(k === "capacity_ah" ? "select" : "span");
    if (k === "capacity_ah") {
      input.value = v === null ? "" : +(v * 1000).toPrecision(7);
      unit.name = "cp_capacity_ah_unit";
      unit.append(new Option("mAh"), new Option("Ah"));
    } else {
      input.value = v ?? "";
      unit.textContent = CELL_UNITS.find(([suffix]) => k.endsWith(suffix))?.[1] ?? "";
    }
    label.append(`${k.replace(/_(v|ah|per_ah|v_per_ah|ohm|per_h|h|k|ah_per_k|kg|wh_per_kg)$/, "")} `, input, " ", unit);
    box.append(label);
  }
}
function cellParamsToml(f) {
  const lines = ["[battery.params]"];
  for (const e of $("cell-params").querySelectorAll("input")) {
    const raw = e.value.trim();
    if (raw === "") continue;
    const key = e.name.slice(3);
    let v = Number(raw);
    if (!Number.isFinite(v)) throw new Error(`cell ${key}: '${raw}' is not a number`);
    if (key === "capacity_ah" && f.elements.cp_capacity_ah_unit.value === "mAh") v /= 1000;
    lines.push(`${key} = ${v}`);
  }
  return `${lines.join("\n")}\n`;
}

// A drive file's sections from the drive form (the CLI's format, so a user can paste it
// into a drive.toml and add the [propeller]).
function driveToml() {
  const f = $("drive-form");
  const n = (name) => number(f, name);
  // A field left blank is left out: the drive file estimates it (and says so in a note).
  const optional = (key, name, read = number) => (f.elements[name].value.trim() === "" ? "" : `${key} = ${read(f, name)}\n`);
  return `drives = ${n("drives")}
secondary_current_a = ${n("secondary")}
[battery]
cell = "${f.elements.cell.value}"
series = ${n("series")}
parallel = ${n("parallel")}
${f.elements.cell.value === "custom" ? cellParamsToml(f) : ""}[motor]
kv_rpm_per_v = ${n("kv")}
${optional("resistance_ohm", "motor_r")}${optional("no_load_current_a", "motor_i0")}${optional("mass_kg", "motor_mass", si)}max_current_a = ${n("motor_imax")}
[esc]
max_current_a = ${n("esc_imax")}
efficiency = ${n("esc_eta")}
[wire]
length_m = ${n("wire_len")}
diameter_m = ${n("wire_dia") / 1000}
[gearbox]
ratio = ${n("gear_ratio")}
efficiency = ${n("gear_eta")}
`;
}

async function applyDrive() {
  show("drive-error");
  $("drive-notes").replaceChildren();
  try {
    const toml = driveToml();
    await tools();
    const { report } = adopt(workshop.set_drive(toml));
    listInto("drive-notes", report.notes ?? []);
    everything();
  } catch (e) {
    show("drive-error", e);
  }
}


// The propeller: the bundle's map, or one computed here from D × P (the CLI's
// `tailless prop map --diameter … --pitch … --blades … --style … --rpm … --advance-ratio …`).
// Or a map from data: a shipped APC PER3 table (served beside the page, maps/), or the
// user's own files (APC PER3, UIUC, a map CSV), as a drive file's [propeller] reads them.
function dataFormat(names, first) {
  if (names.every((n) => n.endsWith(".csv"))) return "csv";
  if (names.length === 1 && /PER3|^\s*PROP RPM/m.test(first)) return "apc-per3";
  return "uiuc";
}
async function applyPropellerData(f, source) {
  const files = source === "file" ? [...$("prop-file").files] : [];
  if (source === "file" && !files.length) throw new Error("prop_file: choose the map's file(s) first");
  const named = source === "file"
    ? await Promise.all(files.map(async (x) => [x.name, await x.text()]))
    : [[source.slice(4), await (await fetch(`maps/${source.slice(4)}`)).text()]];
  const spec = {
    format: dataFormat(named.map((n) => n[0]), named[0][1]), files: named.map((n) => n[0]),
    rpm_min: number(f, "prop_rpm_min"), rpm_max: number(f, "prop_rpm_max"),
  };
  await tools();
  const { report: out, headline: h } = adopt(workshop.set_propeller_data(JSON.stringify(spec), named.map((n) => n[1])));
  const c = out.coverage;
  $("prop-summary").textContent = `${out.propeller} (${spec.format}): ${c.rpms.length} speeds ${c.rpms[0]}–${c.rpms[c.rpms.length - 1]} RPM, ` +
    `J ${c.advance_ratio_axis[0].toFixed(2)}–${c.advance_ratio_axis[1].toFixed(2)}, diameter ${(h.drive.propeller_diameter_m / 0.0254).toFixed(1)} in.`;
  listInto("prop-notes", c.notes);
  drawMap();
}

// The map the vehicle flies now, whatever its source: CT and η against J at up to five of
// its speeds, one ramp of colours from the slowest.
function drawMap() {
  const m = JSON.parse(calc.propeller_map());
  const step = Math.max(1, Math.ceil(m.curves.length / 5));
  const pick = m.curves.filter((_, k) => k % step === 0);
  // One legend entry a speed: CT solid on the left axis, η dashed on the right, one colour.
  lineChart($("prop-chart"), pick.flatMap((c, k) => [
    { label: `${c.rpm} RPM`, points: m.advance_ratio.map((j, i) => [j, c.ct[i]]), color: k },
    { label: "", points: m.advance_ratio.map((j, i) => [j, c.efficiency[i] ?? NaN]), axis: "right", color: k },
  ]), { x: "advance ratio J", left: "CT (solid lines)", right: "η (dashed lines)", sequential: true });
}

async function applyPropeller() {
  const f = $("prop-form");
  show("prop-error");
  $("prop-summary").textContent = "";
  listInto("prop-notes", []);
  lastMap = null;
  try {
    const source = f.elements.prop_source.value;
    if (source === "bundle") {
      // Nothing to undo until the workshop has made something.
      if (workshop) adopt(workshop.reset_propeller());
      drawMap();
      return;
    }
    if (source !== "dxp") {
      await applyPropellerData(f, source);
      return;
    }
    const spec = {
      diameter_m: si(f, "prop_d"), pitch_m: si(f, "prop_p"), blades: number(f, "prop_blades"),
      style: f.elements.prop_style.value, rpm: f.elements.prop_rpm.value.trim(),
      advance_ratio: f.elements.prop_j.value.trim(),
    };
    if (!Number.isInteger(spec.blades) || spec.blades < 2 || spec.blades > 6) throw new Error(`prop_blades: ${spec.blades} must be a whole number 2–6`);
    await tools();
    const t0 = performance.now();
    lastMap = adopt(workshop.set_propeller(JSON.stringify(spec))).report;
    const ms = performance.now() - t0;
    $("prop-summary").dataset.ms = ms.toFixed(1);
    $("prop-summary").textContent = `${lastMap.propeller}: ${lastMap.points} points over ${lastMap.rpms} speeds in ${ms.toFixed(0)} ms; ${lastMap.skipped.length} skipped.`;
    listInto("prop-notes", [...lastMap.warnings, ...lastMap.skipped.map((k) => `skipped ${k.airspeed_m_s} m/s, ${k.rpm} RPM: ${k.reason}`)]);
    drawMap();
  } catch (e) {
    lastMap = null;
    $("prop-chart").replaceChildren();
    show("prop-error", e);
  }
}

// The inputs, as URL query and local storage.
const FORMS = ["drive-form", "prop-form", "point-form", "perf-form", "battery-form"];
function saveState() {
  const q = new URLSearchParams();
  for (const id of FORMS) for (const e of $(id).elements) if (e.name) q.set(e.name, e.value);
  // The mission, when it is not the example's.
  if ($("mission-toml").value !== itu.mission) q.set("mission", $("mission-toml").value);
  history.replaceState(null, "", `?${q}`);
  try { localStorage.setItem("tailless", q.toString()); } catch { /* private mode: the URL still holds it */ }
}
// The inputs kept (the link's, else the last visit's) and where they came from ("link",
// "kept" or ""), for the status line to say.
function storedState() {
  let q = new URLSearchParams(location.search);
  let from = [...q.keys()].length ? "link" : "";
  if (!from) {
    try { q = new URLSearchParams(localStorage.getItem("tailless") ?? ""); } catch { /* none kept */ }
    if ([...q.keys()].length) from = "kept";
  }
  return { q, from };
}
function restoreState(q) {
  for (const id of FORMS) for (const e of $(id).elements) if (e.name && q.has(e.name)) e.value = q.get(e.name);
  if (q.has("mission")) $("mission-toml").value = q.get("mission");
}

async function loadBundle(file) {
  show("bundle-error");
  try {
    const bytes = new Uint8Array(await file.arrayBuffer());
    calc.load_bundle(bytes, file.name);
    flyBundle(bytes, file.name);
  } catch (e) {
    show("bundle-error", e);
    // The refused bundle left no vehicle: back to the example, so the page keeps working.
    calc = new Calculator(itu.bundle, "itu-tailless");
    flyBundle(itu.bundle, "itu-tailless");
  }
  everything();
}

function everything() {
  headline();
  try { drawMap(); } catch (e) { show("prop-error", e); }
  point();
  performancePoint();
  curves();
  battery();
  mission();
}

const fetched = async (path) => {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: ${r.status} ${r.statusText}`);
  return r;
};

async function main() {
  performance.mark("tailless:main");
  // The example's mission file and planform are not the first result's: awaited after it.
  const texts = Promise.all([
    fetched("itu/mission.toml").then((r) => r.text()),
    fetched("itu/planform.json").then((r) => r.json()),
  ]);
  // The first module compiled and the bundle fetched as the page was read (index.html),
  // then instantiated at once (initSync): no task boundary between here and the first
  // result, so the browser lays the page out and paints it once, with the numbers in it,
  // not first empty. A server that does not say application/wasm fails the streaming
  // compile: then the module is fetched and compiled here.
  const early = window.taillessEarly ?? {};
  const [module, ituBuffer] = await Promise.all([
    (early.module ?? Promise.reject(new Error("no early compile"))).catch(() => null),
    early.bundle ?? fetched("itu/bundle.bin").then((r) => r.arrayBuffer()),
  ]);
  if (module) initSync({ module });
  else await init({ module_or_path: new URL("pkg/tailless_wasm_bg.wasm", import.meta.url) });
  const ituBundle = new Uint8Array(ituBuffer);
  performance.mark("tailless:module");
  itu = { bundle: ituBundle, mission: null, planform: null };
  const example = async () => {
    [itu.mission, itu.planform] = await texts;
  };
  calc = new Calculator(itu.bundle, "itu-tailless");
  flyBundle(itu.bundle, "itu-tailless");
  defaultBuilder();
  let builtinCell = $("drive-form").elements.cell.value;
  const { q, from: restored } = storedState();
  // A typed cell's fields are the second module's (a built-in cell's parameters): made
  // before the kept values go into them.
  if (q.get("cell") === "custom") await cellFields(builtinCell);
  restoreState(q);
  const missionText = () => { if (!q.has("mission")) $("mission-toml").value = itu.mission; };
  $("cell-params").hidden = $("drive-form").elements.cell.value !== "custom";
  $("drive-form").elements.cell.addEventListener("change", async (e) => {
    const custom = e.target.value === "custom";
    if (custom) await cellFields(builtinCell);
    else builtinCell = e.target.value;
    $("cell-params").hidden = !custom;
  });
  // A link with a drive in it reproduces that drive; one with a propeller, the propeller
  // (a user's own file cannot come back). Both draw, so the charts' module first.
  const linkedDrive = new URLSearchParams(location.search).has("series");
  if ($("prop-form").elements.prop_source.value === "file") $("prop-form").elements.prop_source.value = "bundle";
  const linkedPropeller = $("prop-form").elements.prop_source.value !== "bundle";
  if (linkedDrive || linkedPropeller) {
    await example();
    missionText();
    await picturesReady();
  }
  if (linkedDrive) await applyDrive();
  if (linkedPropeller) await applyPropeller();
  // The first result: the first module's numbers, before the charts' module is waited on.
  performance.mark("tailless:restored");
  headline();
  point();
  performancePoint();
  performance.mark("tailless:first");
  $("status").dataset.firstMs = performance.now().toFixed(1);
  await example();
  missionText();
  await picturesReady();
  everything();
  $("status").textContent = {
    link: "Ready: the inputs from the link, on the ITU example's bundle, computed in this page.",
    kept: "Ready: your inputs from the last visit, on the ITU example's bundle, computed in this page.",
  }[restored] ?? "Ready: the ITU example, computed in this page.";
  $("status").dataset.ready = "1";
  $("status").dataset.ms = performance.now().toFixed(1);
  // Each input re-renders what depends on it within the frame; the time it took is kept
  // on the form (data-render-ms) for the budget's measurement.
  const timed = (form, f) => $(form).addEventListener("input", () => {
    const t0 = performance.now();
    saveState();
    f();
    $(form).dataset.renderMs = (performance.now() - t0).toFixed(2);
  });
  timed("point-form", () => { point(); performancePoint(); curves(); });
  timed("battery-form", battery);
  timed("perf-form", performancePoint);
  $("fly").addEventListener("click", () => { saveState(); mission(); });
  $("segment-add").addEventListener("click", () => $("mission-builder").append(segmentRow("cruise")));
  $("mission-build").addEventListener("click", () => {
    $("mission-toml").value = builtMissionToml();
    saveState();
    mission();
  });
  $("drive-apply").addEventListener("click", () => { saveState(); applyDrive(); });
  $("prop-apply").addEventListener("click", async () => {
    if ($("prop-form").elements.prop_source.value === "bundle") $("prop-form").elements.prop_source.value = "dxp";
    saveState();
    await applyPropeller();
    everything();
  });
  $("prop-form").elements.prop_source.addEventListener("change", async (e) => {
    saveState();
    // A user's file waits for the file; the others apply at once.
    if (e.target.value === "file" && !$("prop-file").files.length) return;
    await applyPropeller();
    everything();
  });
  $("prop-file").addEventListener("change", async () => {
    $("prop-form").elements.prop_source.value = "file";
    await applyPropeller();
    everything();
  });
  $("prop-csv").addEventListener("click", () => lastMap && download("prop_map.csv", lastMap.csv, "text/csv"));
  $("drive-reset").addEventListener("click", () => {
    show("drive-error");
    if (workshop) adopt(workshop.reset_drive());
    everything();
  });
  $("bundle").addEventListener("change", (e) => e.target.files[0] && loadBundle(e.target.files[0]));
  $("replay-log").addEventListener("change", (e) => { replayFile = e.target.files[0] || null; replayLog(); });
  $("replay-form").addEventListener("change", (e) => { if (e.target.id !== "replay-log") replayLog(); });
  const replayDrop = $("replay-drop");
  replayDrop.addEventListener("dragover", (e) => { e.preventDefault(); replayDrop.classList.add("over"); });
  replayDrop.addEventListener("dragleave", () => replayDrop.classList.remove("over"));
  replayDrop.addEventListener("drop", (e) => {
    e.preventDefault();
    replayDrop.classList.remove("over");
    if (e.dataTransfer.files[0]) { replayFile = e.dataTransfer.files[0]; replayLog(); }
  });
  $("replay-json").addEventListener("click", () => kept("replay-chart") && download("replay.json", kept("replay-chart"), "application/json"));
  $("replay-csv").addEventListener("click", replayCsv);
  const drop = $("drop");
  drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
  drop.addEventListener("dragleave", () => drop.classList.remove("over"));
  drop.addEventListener("drop", (e) => {
    e.preventDefault();
    drop.classList.remove("over");
    if (e.dataTransfer.files[0]) loadBundle(e.dataTransfer.files[0]);
  });
  $("point-json").addEventListener("click", () => lastPoint && download("point.json", JSON.stringify(lastPoint), "application/json"));
  $("point-csv").addEventListener("click", () => {
    if (!lastPoint) return;
    const keys = Object.keys(lastPoint).filter((k) => typeof lastPoint[k] === "number");
    download("point.csv", `${keys.join(",")}\n${keys.map((k) => lastPoint[k]).join(",")}\n`, "text/csv");
  });
  // What a chart or table shows, as the CLI's --json gives it (kept on the element), and
  // as CSV: the sweep's points one row each, the curves as battery curve --csv writes them.
  const kept = (id) => $(id).dataset.json;
  $("perf-json").addEventListener("click", () => kept("perf-result") && download("performance.json", kept("perf-result"), "application/json"));
  $("sweep-json").addEventListener("click", () => kept("throttle-chart") && download("sweep.json", kept("throttle-chart"), "application/json"));
  $("sweep-csv").addEventListener("click", () => {
    if (!kept("throttle-chart")) return;
    const pts = JSON.parse(kept("throttle-chart")).points;
    const cols = Object.keys(pts[0] ?? {});
    download("sweep.csv", `${cols.join(",")}\n${pts.map((p) => cols.map((c) => p[c]).join(",")).join("\n")}\n`, "text/csv");
  });
  $("discharge-json").addEventListener("click", () => kept("discharge-chart") && download("curves.json", kept("discharge-chart"), "application/json"));
  $("discharge-csv").addEventListener("click", () => {
    if (!kept("discharge-chart")) return;
    const rows = JSON.parse(kept("discharge-chart")).curves.flatMap((c) => c.capacity_ah.map((q, i) => `${c.current_a},${q},${c.voltage_v[i]}`));
    download("curves.csv", `current_a,capacity_ah,voltage_v\n${rows.join("\n")}\n`, "text/csv");
  });
  $("mission-json").addEventListener("click", () => lastMission && download("mission.json", JSON.stringify(lastMission), "application/json"));
  $("mission-csv").addEventListener("click", () => {
    if (!lastMission) return;
    const s = lastMission.series;
    const cols = Object.keys(s);
    const rows = s.time_s.map((_, i) => cols.map((c) => s[c][i]).join(","));
    download("mission.csv", `${cols.join(",")}\n${rows.join("\n")}\n`, "text/csv");
  });
}

main().catch((e) => { $("status").textContent = `The core did not start: ${e.message ?? e}`; });
