#!/usr/bin/env bash
# Builds Snell's firmware (examples/firmware), runs it under QEMU, checks that every checksum equals the
# host's render of the same scene in the same numeric type, checks that a deliberate stack overflow faults
# (the stack guard), measures flash, static RAM, peak stack and instructions per pixel, and compares them
# with examples/firmware/budgets.txt: any that grows by more than 10% fails. Budgets are instruction
# counts and bytes, never time.
#
#   scripts/embedded-check.sh           check (what CI runs)
#   scripts/embedded-check.sh --bless   write the measured values as the new budgets (review the diff)
#   scripts/embedded-check.sh --trim    also print flash and RAM with each compile-time feature off (about
#                                       20 more firmware builds; not run by CI)
#
# Needs qemu-system-arm, the rustup targets thumbv6m-none-eabi and thumbv7em-none-eabihf and the
# llvm-tools component; with INSTALL=1 (CI sets it) it installs whatever is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
fw="$root/examples/firmware"
budgets="$fw/budgets.txt"
out="$root/target/embedded"
mkdir -p "$out"

mode=check
trim=0
for arg in "$@"; do
  case "$arg" in
    --bless) mode=bless ;;
    --trim) trim=1 ;;
    *) echo "usage: $0 [--bless] [--trim]" >&2; exit 2 ;;
  esac
done

# ---- tools
if ! command -v qemu-system-arm >/dev/null; then
  if [ "${INSTALL:-0}" = 1 ]; then
    apt-get update -qq && apt-get install -y -qq qemu-system-arm >/dev/null
  else
    echo "embedded-check: qemu-system-arm is missing (apt-get install qemu-system-arm, or INSTALL=1)" >&2
    exit 1
  fi
fi
if [ "${INSTALL:-0}" = 1 ]; then
  rustup target add thumbv6m-none-eabi thumbv7em-none-eabihf >/dev/null
  rustup component add llvm-tools >/dev/null
fi
host=$(rustc -vV | sed -n 's/^host: //p')
llvm_size="$(rustc --print sysroot)/lib/rustlib/$host/bin/llvm-size"
if [ ! -x "$llvm_size" ]; then
  echo "embedded-check: llvm-size is missing (rustup component add llvm-tools, or INSTALL=1)" >&2
  exit 1
fi

# ---- firmware configurations: name, target, cargo profile, feature arguments, QEMU machine arguments.
# m0 and m4f are the firmware as shipped (f32 and fixed point, dielectrics, the BVH, solid textures for the
# business card's floor; no image textures, which no firmware scene uses); m4f-f64 is f64 alone, for
# comparison (no textures: its scenes have none).
configs=(
  "m0|thumbv6m-none-eabi|size||-cpu cortex-m0 -machine microbit"
  "m4f|thumbv7em-none-eabihf|release||-cpu cortex-m4 -machine mps2-an386"
  "m4f-f64|thumbv7em-none-eabihf|release|--no-default-features --features f64,bvh,dielectrics|-cpu cortex-m4 -machine mps2-an386"
)
qemu_common="-icount shift=5 -display none -monitor none -serial none -semihosting-config enable=on,target=native"

measured="$out/measured.txt"
reports="$out/reports.txt"
: >"$measured"
: >"$reports"

# Flash (vector table, code, read-only data, initialised data) and static RAM (data, bss, uninit).
sizes() {
  "$llvm_size" -A "$1" | awk '
    $1 == ".vector_table" || $1 == ".text" || $1 == ".rodata" { flash += $2 }
    $1 == ".data" { flash += $2; ram += $2 }
    $1 == ".bss" || $1 == ".uninit" { ram += $2 }
    END { print flash, ram }'
}

elf_of() { # target profile
  local dir=$2
  [ "$2" = dev ] && dir=debug
  echo "$fw/target/$1/$dir/snell-qemu"
}

build() { # target profile [cargo args...]
  local target=$1 profile=$2
  shift 2
  (cd "$fw" && cargo build -q -p snell-qemu --target "$target" --profile "$profile" "$@")
}

for c in "${configs[@]}"; do
  IFS='|' read -r name target profile args machine <<<"$c"
  echo "== firmware $name ($target, profile $profile${args:+, $args})"
  # shellcheck disable=SC2086
  build "$target" "$profile" $args
  elf=$(elf_of "$target" "$profile")
  read -r flash ram < <(sizes "$elf")
  echo "$name - - flash $flash" >>"$measured"
  echo "$name - - ram $ram" >>"$measured"
  log="$out/$name.log"
  # shellcheck disable=SC2086
  if ! timeout 1200 qemu-system-arm $machine $qemu_common -kernel "$elf" </dev/null >"$log" 2>&1; then
    cat "$log" >&2
    echo "embedded-check: firmware $name failed under QEMU" >&2
    exit 1
  fi
  if grep -q "snell: error\|INCOMPLETE\|panic" "$log" || ! grep -q "snell: done failures=0" "$log"; then
    cat "$log" >&2
    echo "embedded-check: firmware $name reported a failure" >&2
    exit 1
  fi
  # The stack guard: the same firmware, told to overflow its stack on purpose, must fault, report it and
  # exit with a failure, with the static data (the arena, filled with a pattern first) intact.
  ovf="$out/$name-overflow.log"
  rc=0
  # shellcheck disable=SC2086
  timeout 60 qemu-system-arm $machine ${qemu_common/target=native/target=native,arg=snell-qemu,arg=stack-overflow-test} \
    -kernel "$elf" </dev/null >"$ovf" 2>&1 || rc=$?
  if [ "$rc" != 1 ] || ! grep -q "^snell: stack overflow: " "$ovf" || ! grep -q "^snell: stack-overflow-test: arena .* intact$" "$ovf"; then
    cat "$ovf" >&2
    echo "embedded-check: firmware $name: a stack overflow did not fault cleanly (exit code $rc)" >&2
    exit 1
  fi
  echo "stack guard: $(grep "^snell: stack overflow: " "$ovf" | sed 's/^snell: //')"
  grep "^snell: scene=" "$log" | sed "s/^/$name /" >>"$reports"
  awk -v name="$name" '
    /^snell: scene=/ {
      for (i = 1; i <= NF; i++) {
        split($i, kv, "=")
        v[kv[1]] = kv[2]
      }
      print name, v["scene"], v["numeric"], "instructions_per_pixel", v["instructions_per_pixel"]
      if (v["stack"] > stack) stack = v["stack"]
    }
    END { print name, "-", "-", "stack", stack }' "$log" >>"$measured"
done

# ---- determinism: the host renders every (scene, size, display, numeric) the firmware did
echo "== host checksums of the same scenes and numeric types"
jobs="$out/jobs.txt"
# A scene is examples/scenes/NAME.snl, or examples/scenes/peers/NAME.snl (the business card).
awk '{
    for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
    path = "examples/scenes/" v["scene"] ".snl"
    if (system("test -f " path) != 0) path = "examples/scenes/peers/" v["scene"] ".snl"
    print path, v["size"], v["display"], v["numeric"]
  }' "$reports" | sort -u >"$jobs"
cargo run -q --profile test -p snell-display --example checksum <"$jobs" >"$out/host.txt"
# The comparable part of a report: from `scene=` up to the end of the statistics.
comparable() { sed -E 's/^.*(scene=.*stats=Stats \{[^}]*\}).*$/\1/'; }
comparable <"$out/host.txt" | sort -u >"$out/host-cmp.txt"
sed -E 's/^[^ ]+ //' "$reports" | comparable | sort -u >"$out/firmware-cmp.txt"
if ! diff -u "$out/host-cmp.txt" "$out/firmware-cmp.txt" >"$out/determinism.diff"; then
  cat "$out/determinism.diff" >&2
  echo "embedded-check: firmware and host renders differ (above: - host, + firmware)" >&2
  exit 1
fi
echo "$(wc -l <"$out/host-cmp.txt") renders: firmware checksums and statistics equal the host's, bit for bit"

# ---- budgets
if [ "$mode" = bless ]; then
  {
    echo "# Budgets of Snell's firmware, checked by scripts/embedded-check.sh (fails above +10%)."
    echo "# config scene numeric metric value; flash, ram and stack in bytes, instructions per pixel under QEMU."
    echo "# Regenerate with scripts/embedded-check.sh --bless after an intended change, and say why in the commit."
    cat "$measured"
  } >"$budgets"
  echo "budgets written to ${budgets#"$root"/}"
fi
echo "== budgets (${budgets#"$root"/}; a value may grow by at most 10%)"
row='%-8s %-15s %-6s %-23s %12s %12s %8s  %s\n'
# shellcheck disable=SC2059
printf "$row" config scene numeric metric measured budget change status
if ! awk -v row="$row" '
  FNR == NR { if ($0 !~ /^#/ && NF == 5) budget[$1 " " $2 " " $3 " " $4] = $5; next }
  {
    b = budget[$1 " " $2 " " $3 " " $4]
    if (b == "") { status = "NO BUDGET"; change = ""; fail = 1 }
    else {
      change = sprintf("%+.1f%%", 100.0 * ($5 - b) / b)
      if ($5 > b * 1.10) { status = "OVER"; fail = 1 } else { status = "ok" }
    }
    printf row, $1, $2, $3, $4, $5, b, change, status
  }
  END { exit fail }
' "$budgets" "$measured"; then
  echo "embedded-check: a budget is exceeded or missing (bless intended changes with --bless)" >&2
  exit 1
fi

# ---- compile-time trimming: flash and RAM with features off (built, not run: without `dielectrics` the
# scenes, which all have glass, would be refused when parsed). The first row of each machine has every
# feature it can hold (the micro:bit's 256 KiB of flash do not take f64 beside f32 and fixed point); each
# row below turns one off; then the firmware as shipped, and the least a scene here needs in each type.
if [ "$trim" = 1 ]; then
  echo "== flash and static RAM by feature set (docs/embedded.md)"
  printf "%-8s %-56s %10s %10s\n" config features flash ram
  m0_all="f32,fixed,bvh,dielectrics,textures,image-textures,antialias"
  m4f_all="f32,fixed,f64,bvh,dielectrics,textures,image-textures,antialias"
  without() { # list feature: the list without the feature (and without image-textures with textures)
    local drop=$2
    [ "$drop" = textures ] && drop="textures|image-textures"
    tr ',' '\n' <<<"$1" | grep -Evx "$drop" | paste -sd, -
  }
  variants=("m0|thumbv6m-none-eabi|size|$m0_all")
  for f in antialias image-textures textures dielectrics bvh fixed f32; do
    variants+=("m0|thumbv6m-none-eabi|size|$(without "$m0_all" "$f")")
  done
  variants+=(
    "m0|thumbv6m-none-eabi|size|f32,fixed,bvh,dielectrics,textures"
    "m0|thumbv6m-none-eabi|size|fixed,dielectrics"
    "m0|thumbv6m-none-eabi|size|f32,dielectrics"
    "m4f|thumbv7em-none-eabihf|release|$m4f_all"
  )
  for f in antialias image-textures textures dielectrics bvh f64 fixed f32; do
    variants+=("m4f|thumbv7em-none-eabihf|release|$(without "$m4f_all" "$f")")
  done
  variants+=(
    "m4f|thumbv7em-none-eabihf|release|f32,fixed,bvh,dielectrics,textures"
    "m4f|thumbv7em-none-eabihf|release|f32,dielectrics"
    "m4f|thumbv7em-none-eabihf|release|fixed,dielectrics"
  )
  for v in "${variants[@]}"; do
    IFS='|' read -r name target profile features <<<"$v"
    trim_log="$out/trim-$name-${features//,/-}.log"
    if ! build "$target" "$profile" --no-default-features --features "$features" \
      --target-dir "$fw/target/trim" 2>"$trim_log"; then
      # A feature set larger than the part's flash fails to link; say so and go on.
      if grep -q "will not fit in region\|overflowed by" "$trim_log"; then
        printf "%-8s %-56s %10s %10s\n" "$name" "$features" "no fit" "-"
        continue
      fi
      cat "$trim_log" >&2
      exit 1
    fi
    read -r flash ram < <(sizes "$fw/target/trim/$target/$profile/snell-qemu")
    printf "%-8s %-56s %10s %10s\n" "$name" "$features" "$flash" "$ram"
  done
fi
echo "== embedded check passed"
