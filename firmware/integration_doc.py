#!/usr/bin/env python3
"""Writes docs/autopilot-integration.md from its template and the figures CI measures on
the emulated Cortex-M4F, so the page an integrator reads cannot go stale: with --check it
fails, showing the difference, when the committed page is not what the measurements give.

usage: integration_doc.py STACK_OUT ESTIMATE_OUT FLASH_OUT HEADER BUNDLE [--check]
  STACK_OUT     what `cargo run --release --bin stack` printed (stack and struct sizes)
  ESTIMATE_OUT  what `cargo run --release --bin estimate` printed (instructions per update)
  FLASH_OUT     code_size.py's line for the estimator_flash binary
  HEADER        firmware/capi/include/tailless.h (the storage the header reserves)
  BUNDLE        the bundle the firmware carries (its size)
"""
import difflib
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TEMPLATE = os.path.join(HERE, "..", "docs", "autopilot-integration.md.in")
PAGE = os.path.join(HERE, "..", "docs", "autopilot-integration.md")
CLOCK_HZ = 168e6  # an STM32F4 flight controller's


def one(pattern, text, what):
    m = re.search(pattern, text, re.M)
    if not m:
        sys.exit(f"integration_doc: no {what} in the measurements ({pattern})")
    return m


def figures(stack, estimate, flash, header, bundle):
    f = {}
    for name, b in re.findall(r"^# stack (\w+) (\d+) bytes", stack, re.M):
        f[f"stack_{name}"] = int(b)
    sizes = dict(re.findall(r"^# size (\S+) (\d+) B", stack, re.M))
    f["vehicle_used"] = int(sizes["Vehicle"])
    f["estimator_used"] = int(sizes["Estimator"])
    m = one(r"mean (\d+), most (\d+), over (\d+) updates", estimate, "instruction count")
    f["update_mean"], f["update_most"], f["updates"] = (int(x) for x in m.groups())
    m = one(r"\.text (\d+) B \+ \.rodata (\d+) B - carried data (\d+) B = (\d+) B", flash, "code size")
    f["flash_text"], f["flash_rodata"], _, f["flash_code"] = (int(x) for x in m.groups())
    f["vehicle_reserved"] = int(one(r"#define TAILLESS_VEHICLE_SIZE (\d+)", header, "vehicle size").group(1))
    f["estimator_reserved"] = int(one(r"#define TAILLESS_ESTIMATOR_SIZE (\d+)", header, "estimator size").group(1))
    f["bundle_bytes"] = bundle
    us = f["update_most"] / CLOCK_HZ * 1e6
    f["update_us_168"] = f"{us:.0f}"
    f["update_pct_10hz"] = f"{10 * us / 1e6 * 100:.2f}"
    return f


def main():
    args = [a for a in sys.argv[1:] if a != "--check"]
    check = "--check" in sys.argv
    stack, estimate, flash, header = (open(p, encoding="utf-8").read() for p in args[:4])
    f = figures(stack, estimate, flash, header, os.path.getsize(args[4]))
    # The table cell's filter, from bin/ecm's line.
    ecm = open(args[5], encoding="utf-8").read()
    m = one(r"ecm estimator on qemu mps2-an386: update mean (\d+), most (\d+)", ecm, "table-cell update")
    f["table_update_mean"], f["table_update_most"] = (int(x) for x in m.groups())
    page = open(TEMPLATE, encoding="utf-8").read()
    for k, v in f.items():
        page = page.replace(f"@{k}@", str(v))
    left = re.findall(r"@\w+@", page)
    if left:
        sys.exit(f"integration_doc: no figure for {', '.join(sorted(set(left)))}")
    page = "<!-- Written by firmware/integration_doc.py from docs/autopilot-integration.md.in and CI's measurements: edit the template. -->\n" + page
    if check:
        now = open(PAGE, encoding="utf-8").read()
        if now != page:
            sys.stdout.writelines(difflib.unified_diff(now.splitlines(True), page.splitlines(True), "committed", "measured"))
            sys.exit("integration_doc: docs/autopilot-integration.md is not what the measurements give: run firmware/integration_doc.py without --check")
        print("docs/autopilot-integration.md matches the measured figures")
    else:
        tmp = PAGE + ".tmp"
        open(tmp, "w", encoding="utf-8").write(page)
        os.replace(tmp, PAGE)
        print(f"wrote {PAGE}")


if __name__ == "__main__":
    main()
