#!/usr/bin/env bash
# Instructions by function of one firmware render under QEMU (Debian's qemu-system-arm 7.2, which ships no
# TCG plugins): QEMU logs every translation block as it translates it (`-d in_asm`: one line per guest
# instruction) and every time it runs one (`-d exec`, with `nochain` so that chained blocks are logged
# too, and the symbol of its first instruction); this counts the instructions of each block run and sums
# them by function. The whole run is counted (boot, calibration, parse and set-up too), so the total is
# somewhat above the render's `render_instructions`; the firmware's own count is printed beside it.
# Blocks are attributed to the function of their first instruction (a block never crosses a branch, so
# only fall-through into a following symbol could be misattributed).
#
#   scripts/qemu-profile.sh m4f|m0 SCENE NUMERIC [DIVIDE [TOP]]
#   scripts/qemu-profile.sh m4f business-card f32 1 25
#
# DIVIDE (default 1) renders the scene's view at a size DIVIDE times smaller on each axis (`divide=N` on the
# firmware's command line), for renders too long to log whole.
#
# Builds and runs the firmware as shipped (m0: profile size, m4f: release, default features: the same build
# as scripts/embedded-check.sh's m0 and m4f rows; that script builds its m4f-f64 row last, into the same
# file, so the firmware is always built here first), with `only=SCENE numeric=NUMERIC` on the semihosting
# command line, so that it renders that one alone; the script fails if nothing was rendered. The log
# is streamed, never written: QEMU runs about ten times slower while logging. With PCS=FILE, the
# instructions by block (count, address) are written to FILE too, for llvm-symbolizer (source lines).
set -euo pipefail
cd "$(dirname "$0")/.."
fw=examples/firmware
case "${1:-}" in
  m0) target=thumbv6m-none-eabi; profile=size; machine="-cpu cortex-m0 -machine microbit" ;;
  m4f) target=thumbv7em-none-eabihf; profile=release; machine="-cpu cortex-m4 -machine mps2-an386" ;;
  *) echo "usage: $0 m4f|m0 SCENE NUMERIC [DIVIDE [TOP]]" >&2; exit 2 ;;
esac
scene=${2:?scene}
numeric=${3:?numeric}
divide=${4:-1}
top=${5:-30}
(cd "$fw" && cargo build -q -p snell-qemu --target "$target" --profile "$profile")
elf="$fw/target/$target/$profile/snell-qemu"
report=$(mktemp)
trap 'rm -f "$report"' EXIT
# shellcheck disable=SC2086
qemu-system-arm $machine -icount shift=5 -display none -monitor none -serial none \
  -semihosting-config "enable=on,target=native,arg=snell-qemu,arg=only=$scene,arg=numeric=$numeric,arg=divide=$divide" \
  -d in_asm,exec,nochain -D /dev/stderr -kernel "$elf" </dev/null 2>&1 >"$report" |
  mawk -v pcs="${PCS:-}" '
    # in_asm: "IN: symbol", then one "0xADDRESS:  ..." line per instruction, then a blank line.
    /^IN:/ { tb = ""; n = 0; inblock = 1; next }
    inblock && /^0x[0-9a-f]+:/ { if (n == 0) tb = substr($1, 3, 8); n++; next }
    inblock && /^$/ { if (tb != "") size[tb] = n; inblock = 0; next }
    # exec: "Trace 0: HOST [CS_BASE/PC/FLAGS/CFLAGS] symbol"
    /^Trace / {
      split($4, f, "/")
      pc = f[2]
      sym = $5
      k = size[pc] + 0
      by[sym] += k
      atpc[pc] += k
      total += k
      next
    }
    END {
      if (pcs != "") for (p in atpc) printf "%d %s\n", atpc[p], p > pcs
      for (s in by) printf "%d %s\n", by[s], s
      printf "%d TOTAL\n", total
    }' |
  sort -rn | c++filt | sed -E 's/::h[0-9a-f]{16}$//' |
  awk -v top="$top" '
    $2 == "TOTAL" { total = $1; next }
    { line[++n] = $0; v[n] = $1 }
    END {
      printf "%14s %6s  %s\n", "instructions", "share", "function (whole run)"
      for (i = 1; i <= n && i <= top; i++) {
        name = line[i]; sub(/^[0-9]+ /, "", name)
        printf "%14d %5.1f%%  %s\n", v[i], 100 * v[i] / total, name
      }
      printf "%14d %5.1f%%  %s\n", total, 100, "all"
    }'
if ! grep -q "^snell: scene=$scene numeric=$numeric " "$report"; then
  echo "qemu-profile: the firmware rendered no scene=$scene numeric=$numeric (names: the firmware's" \
    "scene list in examples/firmware/qemu/src/main.rs; numeric: f32, fixed):" >&2
  cat "$report" >&2
  exit 1
fi
grep "^snell: scene=" "$report" | tr ' ' '\n' | grep -E "^(scene|numeric|size|render_instructions|instructions_per_pixel)=" | paste -sd' ' -
