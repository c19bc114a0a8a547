"""Code size of a firmware ELF: .text + .rodata less the data it carries (the ITU
bundle), against a ceiling. Usage: code_size.py ELF DATA_BYTES CEILING_BYTES [GOAL_BYTES]."""
import subprocess
import sys

elf, data, ceiling = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
goal = int(sys.argv[4]) if len(sys.argv) > 4 else 49152
size = {}
for line in subprocess.run(["readelf", "-S", "-W", elf], capture_output=True, text=True, check=True).stdout.splitlines():
    fields = line.split("]")[-1].split()
    if fields and fields[0] in (".text", ".rodata"):
        size[fields[0]] = int(fields[4], 16)
code = size[".text"] + size[".rodata"] - data
print(f"code size: .text {size['.text']} B + .rodata {size['.rodata']} B - carried data {data} B"
      f" = {code} B (ceiling {ceiling} B; goal {goal} B)")
sys.exit(1 if code > ceiling else 0)
