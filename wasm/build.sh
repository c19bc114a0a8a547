#!/usr/bin/env bash
# Builds the browser calculator's three modules: the core to wasm32, the JavaScript glue
# by wasm-bindgen (the CLI at exactly the wasm-bindgen crate's version), wasm-opt for size.
#   tailless_wasm         the first module: bundle, headline, propulsion, performance,
#                         the cell's curves, the mission runner (what the first screen needs)
#   tailless_wasm_charts  the charts (the CLI's plotting), fetched beside the first
#   tailless_wasm_tools   the file formats and the propeller solver, loaded when first used
# into wasm/www/pkg/ (--target web), what `python3 -m http.server -d wasm/www` serves, and
# target/wasm-node/ (--target nodejs) for wasm/tests/api.mjs. Then the first module's
# budget: at most FIRST_MAX bytes after wasm-opt and FIRST_GZ_MAX gzipped (issue 38).
set -euo pipefail
cd "$(dirname "$0")/.."
FIRST_MAX=$((300 * 1024))
FIRST_GZ_MAX=$((120 * 1024))
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [ "$have" != "$want" ]; then
  echo "wasm-bindgen-cli $want is needed (found '${have:-none}'): cargo install wasm-bindgen-cli --version $want" >&2
  exit 1
fi
modules=(tailless_wasm tailless_wasm_charts tailless_wasm_tools)
cargo build -p tailless-wasm -p tailless-wasm-charts -p tailless-wasm-tools --profile wasm --locked \
  --target wasm32-unknown-unknown
mkdir -p target/wasm-opt
rm -rf wasm/www/pkg target/wasm-node
for m in "${modules[@]}"; do
  # wasm-opt before wasm-bindgen: Debian's binaryen (108) predates the typed function
  # references wasm-bindgen's output uses, and breaks them; on rustc's output it is safe.
  # -Oz for size; --low-memory-unused as Rust's data and stack start at 1 MiB; the float
  # semantics are IEEE either way, so the numbers do not change.
  wasm-opt -Oz --low-memory-unused --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
    "target/wasm32-unknown-unknown/wasm/$m.wasm" -o "target/wasm-opt/$m.wasm"
  for t in web:wasm/www/pkg nodejs:target/wasm-node; do
    wasm-bindgen --target "${t%%:*}" --no-typescript --remove-name-section --remove-producers-section \
      --out-dir "${t#*:}" "target/wasm-opt/$m.wasm"
  done
done
# The ITU example the page opens on (its bundle, mission file and planform), and the
# shipped APC propeller tables for its map picker, served beside the page.
mkdir -p wasm/www/itu wasm/www/maps
cp tables/itu-tailless/bundle.bin tables/itu-tailless/mission.toml tables/itu-tailless/planform.json wasm/www/itu/
cp tables/propellers/PER3_*.dat wasm/www/maps/
over=0
for m in "${modules[@]}"; do
  f="wasm/www/pkg/${m}_bg.wasm"
  bytes=$(stat -c %s "$f")
  gz=$(gzip -9 -n -c "$f" | wc -c)
  echo "wasm: $m $bytes bytes after wasm-opt ($((bytes / 1024)) KiB), $gz bytes gzipped ($((gz / 1024)) KiB)"
  if [ "$m" = tailless_wasm ] && { [ "$bytes" -gt "$FIRST_MAX" ] || [ "$gz" -gt "$FIRST_GZ_MAX" ]; }; then
    echo "the first module is over its budget of $FIRST_MAX bytes, $FIRST_GZ_MAX gzipped" >&2
    over=1
  fi
done
exit "$over"
