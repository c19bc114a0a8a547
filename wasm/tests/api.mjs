// The wasm modules themselves (target/wasm-node, from wasm/build.sh) under node, against
// the CLI's --json for the same cases: every figure must be identical (the same f32 core).
// The first module flies; the second (the tools) reads the mission file and makes the
// propeller maps, handing them over as bundles, as the page does.
// Usage: node wasm/tests/api.mjs DIR, DIR holding the CLI's point.json, throttle.json,
// mission.json (see .ci/run for the commands that write them).
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import { join } from "node:path";

const require = createRequire(import.meta.url);
const { Calculator, itu_mission_bundle } = require("../../target/wasm-node/tailless_wasm.js");
const tools = require("../../target/wasm-node/tailless_wasm_tools.js");
const dir = process.argv[2];
const cli = (name) => JSON.parse(readFileSync(join(dir, name), "utf8"));

let failed = 0;
function same(what, a, b, fields) {
  for (const f of fields) {
    if (typeof a[f] !== "number" || a[f] !== b[f]) {
      console.log(`FAIL ${what}.${f}: CLI ${a[f]}, wasm ${b[f]}`);
      failed++;
    }
  }
}
const CIRCUIT = ["pack_current_a", "pack_voltage_v", "cell_voltage_v", "esc_current_a", "throttle",
  "motor_current_a", "motor_rpm", "prop_rpm", "thrust_n", "shaft_power_w", "electrical_power_w",
  "density_kg_m3"];

const bundle = readFileSync(new URL("../../tables/itu-tailless/bundle.bin", import.meta.url));
const missionToml = readFileSync(new URL("../../tables/itu-tailless/mission.toml", import.meta.url), "utf8");
const calc = new Calculator(bundle, "itu-tailless");
const workshop = new tools.Workshop(bundle, "itu-tailless");
// What the workshop made, flown by the first module; its report.
function adopt(made) {
  const report = JSON.parse(made.json);
  const b = made.bundle;
  made.free();
  if (b) calc.set_vehicle(b); else calc.reset_vehicle();
  return report;
}
same("point", cli("point.json"), JSON.parse(calc.at_thrust(6.5, 19.812, 304.8, 0, 2)), CIRCUIT);
same("throttle", cli("throttle.json"), JSON.parse(calc.at_throttle(0.8, 15, 304.8, 0, 2)), CIRCUIT);
const t0 = performance.now();
const m = JSON.parse(calc.mission(itu_mission_bundle()));
const ms = performance.now() - t0;
same("mission", cli("mission.json"), m,
  ["total_time_s", "energy_wh", "min_cell_voltage_v", "max_pack_current_a", "time_to_climb_s", "steps"]);

// The mission file read by the second module is the first module's own ITU mission.
if (Buffer.compare(Buffer.from(tools.mission_bundle(missionToml)), Buffer.from(itu_mission_bundle())) !== 0) {
  console.log("FAIL the tools' reading of mission.toml differs from the first module's ITU mission"); failed++;
}
// The same mission through the resumable runner, five steps a call: the same figures.
const flight = calc.start_mission(tools.mission_bundle(missionToml));
let calls = 0;
for (let p = { finished: false }; !p.finished; calls++) p = JSON.parse(flight.advance(5));
const streamed = JSON.parse(flight.result());
flight.free();
same("streamed mission", cli("mission.json"), streamed, ["total_time_s", "energy_wh", "min_cell_voltage_v", "max_pack_current_a", "steps"]);
if (calls < 10) { console.log(`FAIL streamed mission: ${calls} calls of 5 steps`); failed++; }

// A propeller from D × P: the CLI's map CSV byte for byte, and the drive on it the CLI's.
const spec = { diameter_m: 0.254, pitch_m: 6 * 0.0254, blades: 3, style: "apce", rpm: "3000..12000:1500", advance_ratio: "0..0.7:0.05" };
const made = adopt(workshop.set_propeller(JSON.stringify(spec)));
if (made.csv !== readFileSync(join(dir, "prop_10x6.csv"), "utf8")) { console.log("FAIL prop map: the CSV differs from the CLI's"); failed++; }
same("prop map", cli("prop_map.json"), made, ["diameter_m", "density_kg_m3", "points", "rpms"]);
same("throttle on the 10x6", cli("throttle_10x6.json"), JSON.parse(calc.at_throttle(0.8, 15, 304.8, 0, 2)), CIRCUIT);
adopt(workshop.reset_propeller());
// APC's 11x7E table as a drive file reads it: the CLI's point on it.
const per3 = readFileSync(join(dir, "PER3_11x7E.dat"), "utf8");
adopt(workshop.set_propeller_data(JSON.stringify({ format: "apc-per3", files: ["PER3_11x7E.dat"], rpm_min: 2000, rpm_max: 12000 }), [per3]));
same("throttle on the APC 11x7E", cli("throttle_apc.json"), JSON.parse(calc.at_throttle(0.8, 15, 304.8, 0, 2)), CIRCUIT);
adopt(workshop.reset_propeller());

// Errors are messages that name the field and the value, never a crash.
function refuses(what, f, words) {
  try {
    f();
    console.log(`FAIL ${what}: accepted`);
    failed++;
  } catch (e) {
    const msg = String(e.message ?? e);
    if (!words.every((w) => msg.includes(w))) {
      console.log(`FAIL ${what}: "${msg}" does not name ${words}`);
      failed++;
    }
  }
}
refuses("throttle 1.5", () => calc.at_throttle(1.5, 10, 0, 0, 0), ["throttle", "1.5"]);
refuses("negative capacity", () => calc.at_thrust(5, 10, 0, 0, -1), ["capacity"]);
refuses("a mission file's bad field", () => tools.mission_bundle(missionToml.replace("throttle = 0.8", "throttle = 1.8")), ["throttle", "1.8"]);
refuses("a cut mission bundle", () => calc.mission(itu_mission_bundle().subarray(0, 20)), ["mission"]);
refuses("a cut vehicle from the workshop", () => calc.set_vehicle(bundle.subarray(0, 100)), ["vehicle", "truncated"]);
refuses("truncated bundle", () => calc.load_bundle(bundle.subarray(0, 100), "cut.bin"), ["cut.bin", "truncated"]);
const headline = JSON.parse(calc.load_bundle(bundle, "bundle.bin"));
if (headline.mass_kg !== 7.573) { console.log(`FAIL headline mass ${headline.mass_kg}`); failed++; }

console.log(`wasm under node ${process.version}: ${failed ? "FAILED" : "identical to the CLI"}; ` +
  `ITU mission with its time series (${m.steps} steps) in ${ms.toFixed(1)} ms`);
process.exit(failed ? 1 : 0);
