#!/usr/bin/env python3
"""Runs every command in README.md's code blocks as a user would type it, so no example
goes stale: `tailless` is the release binary, the working directory a scratch copy of the
files the commands read (tables/, examples/, the test fixtures), so nothing they write
lands in the checkout. Each command must exit 0 and write every file it names (--svg,
--csv, -o, --out, --report).

A few lines are not run here, each for the reason printed beside it: CI runs them in
steps of their own (itself, the page's build and server, the Slurm job array), and the
5900-case study is run on its first cases only (--limit), which is the same code path.

usage: tests/readme/run.py TAILLESS_BINARY [README.md]
"""

import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COPIED = ["tables", "examples", "host-cli/tests/fixtures", "tests/data", "python/examples"]
# A line starting so is not run, for this reason.
SKIPPED = {
    "bash .ci/run": "this is CI itself",
    "bash wasm/build.sh": "the browser step of .ci/run builds the page",
    "python3 -m http.server": "the browser step serves the page to Chromium",
    "sbatch ": "the Slurm step of .ci/run submits this script to a real slurmctld",
    "cargo install": "the binary under test is on PATH instead",
    "pip install ./python": "the Python step of .ci/run builds and installs the same wheel",
}
# Commands shortened here, and how: the same code on fewer cases.
SHORTENED = {
    "tailless explore tables/itu-tailless/explore.toml -o itu-explore": "--limit 4",
}
TIMEOUT_S = 600


def commands(readme):
    """The shell lines of every ```sh block, continuation lines joined, comments out."""
    text = open(readme, encoding="utf-8").read()
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        joined = block.replace("\\\n", " ")
        for line in joined.splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                yield line


def outputs(argv):
    """The files a command says it writes."""
    flags = {"--svg", "--csv", "-o", "--out", "--report", "--samples-csv", "--deck", "--avl"}
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a in flags]


def main():
    binary = os.path.abspath(sys.argv[1])
    readme = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "README.md")
    work = tempfile.mkdtemp(prefix="tailless-readme-")
    for d in COPIED:
        shutil.copytree(os.path.join(ROOT, d), os.path.join(work, d))
    bindir = os.path.join(work, ".bin")
    os.mkdir(bindir)
    os.symlink(binary, os.path.join(bindir, "tailless"))
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ["PATH"])
    ran = failed = skipped = 0
    t_all = time.monotonic()
    for line in commands(readme):
        # The README's first command runs through cargo; the same binary here.
        line = re.sub(r"^cargo run --release(?: --locked)?(?: -q)? -p tailless --", "tailless", line)
        # A trailing comment is the reader's, not the shell's.
        argv = shlex.split(line, comments=True)
        # Globs as the shell expands them, in the scratch directory.
        argv = [x for a in argv for x in (sorted(glob.glob(a, root_dir=work)) or [a] if "*" in a else [a])]
        reason = next((why for start, why in SKIPPED.items() if line.startswith(start)), None)
        if reason:
            print(f"skip  {line}\n      ({reason})")
            skipped += 1
            continue
        for start, extra in SHORTENED.items():
            if line.startswith(start):
                argv += shlex.split(extra)
                print(f"      (shortened: {extra})")
        t0 = time.monotonic()
        try:
            p = subprocess.run(argv, cwd=work, env=env, capture_output=True, text=True, timeout=TIMEOUT_S)
            rc, err = p.returncode, p.stderr
        except subprocess.TimeoutExpired:
            rc, err = "timeout", f"no end within {TIMEOUT_S} s"
        dt = time.monotonic() - t0
        missing = [f for f in outputs(argv) if not os.path.exists(os.path.join(work, f))]
        ran += 1
        if rc == 0 and not missing:
            print(f"ok    {dt:6.1f} s  {line}")
        else:
            failed += 1
            why = f"exit {rc}" if rc != 0 else f"did not write {', '.join(missing)}"
            print(f"FAIL  {dt:6.1f} s  {line}\n      {why}: {err.strip()[-1500:]}")
    print(f"\nREADME: {ran} commands run in {time.monotonic() - t_all:.0f} s, {skipped} not run here (reasons above)")
    print(f"readme: {ran - failed} passed, {failed} failed")
    shutil.rmtree(work, ignore_errors=True)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
