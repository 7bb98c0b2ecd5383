#!/usr/bin/env python3
"""Instructions per pixel by inlined source function, from the block counts of `scripts/qemu-profile.sh`.

    PCS=/tmp/pcs.txt scripts/qemu-profile.sh m4f business-card f32 4
    scripts/qemu-profile-by-source.py /tmp/pcs.txt \
        examples/firmware/target/thumbv7em-none-eabihf/release/snell-qemu 4800 [TOP]

PCS holds one line per translation block run: the instructions it ran in all, and its address.
llvm-symbolizer (Debian's llvm package, or any LLVM's) maps each address to its chain of inlined frames;
a block is counted to the innermost frame that is not a small helper (vector and numeric operators,
iterators, slices, `core`'s float methods), so that a dot product counts to the function that asked for
it. PIXELS is the pixels rendered (80x60 = 4800 at `divide=4` for the 320x240 business card). The whole
run is counted, start-up, calibration spin and scene parse included: read the render's functions.
"""
import collections
import json
import re
import shutil
import subprocess
import sys

HELPERS = {
    "vec3.rs", "real.rs", "f32.rs", "f64.rs", "arith.rs", "macros.rs", "mod.rs", "zip.rs", "enumerate.rs",
    "math.rs", "cmp.rs", "option.rs", "range.rs", "index.rs", "iterator.rs", "bit.rs", "uint_macros.rs",
    "int_macros.rs", "num.rs", "ptr.rs", "slice.rs", "array.rs", "const_ptr.rs", "mut_ptr.rs", "traits.rs",
    "accum.rs", "deref.rs", "function.rs", "result.rs", "convert.rs", "methods.rs", "iter.rs", "copied.rs",
    "map.rs", "sum.rs", "double_ended.rs", "macros_no_frac.rs",
}


def clean(name):
    name = re.sub(r"::h[0-9a-f]{16}$", "", name)
    for a, b in (("$LT$", "<"), ("$GT$", ">"), ("$C$", ","), ("$u20$", " "), ("..", "::")):
        name = name.replace(a, b)
    while True:  # drop generic arguments, innermost first
        shorter = re.sub(r"<[^<>]*>", "", name)
        if shorter == name:
            return name.lstrip("_")
        name = shorter


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    pcs, elf, pixels = sys.argv[1], sys.argv[2], int(sys.argv[3])
    top = int(sys.argv[4]) if len(sys.argv) > 4 else 40
    if shutil.which("llvm-symbolizer") is None:
        sys.exit("qemu-profile-by-source: llvm-symbolizer is not on PATH (Debian: apt-get install llvm;"
                 " rustup's llvm-tools do not ship it)")
    rows = [line.split() for line in open(pcs) if line.strip()]
    out = subprocess.run(
        ["llvm-symbolizer", "--obj=" + elf, "--output-style=JSON", "--demangle"],
        input="\n".join("0x" + a for _, a in rows),
        capture_output=True, text=True, check=True,
    ).stdout.splitlines()
    by = collections.Counter()
    for (count, _), line in zip(rows, out):
        frames = json.loads(line).get("Symbol") or [{}]
        pick = next((f for f in frames if f.get("FileName", "?").split("/")[-1] not in HELPERS), frames[-1])
        key = (clean(pick.get("FunctionName", "?")), pick.get("FileName", "?").split("/")[-1])
        by[key] += int(count)
    total = sum(by.values())
    print(f"{'per pixel':>10}  {'file':14} function (whole run: {total / pixels:.1f} per pixel)")
    for (name, file), count in by.most_common(top):
        print(f"{count / pixels:10.1f}  {file:14} {name}")


if __name__ == "__main__":
    main()
