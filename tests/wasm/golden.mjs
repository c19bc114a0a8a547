// Prints the golden vectors computed by the wasm32 build of tests/wasm under node.
// Usage: node tests/wasm/golden.mjs target/wasm32-unknown-unknown/release/tailless_golden_wasm.wasm
import { readFileSync } from "node:fs";

const bytes = readFileSync(process.argv[2]);
const { instance } = await WebAssembly.instantiate(bytes, {});
const { golden_len, golden_byte } = instance.exports;
const n = Number(golden_len());
const out = new Uint8Array(n);
for (let i = 0; i < n; i++) out[i] = golden_byte(i);
process.stdout.write(`# wasm32-unknown-unknown under node ${process.version}\n`);
process.stdout.write(new TextDecoder().decode(out));
