#!/usr/bin/env bash
# Instructions, modelled cycles, flash and stack of the generated functions on an emulated
# Cortex-M4F (QEMU mps2-an386, f32) and Cortex-M7 (mps2-an500, f64 and f32), side by side with
# Pinocchio's CasADi-generated C of the KR500 on the same cores; prints the tables (markdown).
# By hand, not in CI. See README.md.
#
#   bench/firmware/run.sh
#
# Environment: TARGET_DIR (cargo's target directory, default the repository's target/),
# QEMU (qemu-system-arm), CC_ARM (arm-none-eabi-gcc), NO_INSTALL=1 (fail instead of
# installing what is missing).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
TARGET_DIR="${TARGET_DIR:-$ROOT/target}"
QEMU="${QEMU:-qemu-system-arm}"
CC_ARM="${CC_ARM:-arm-none-eabi-gcc}"
TARGET=thumbv7em-none-eabihf
# the symbols of the images that are not measured code: start-up, printing, state set-up
RUST_HARNESS='^(main|reset|fault|dynsimp_fw_measure::(cases::(run|Runner|print_)|out::|state::|rt::)|core::fmt|core::array)'
C_HARNESS='^(main|reset|fault|put|put_number|put_real|end_line|semihosting|fits|from_bits)$'

say() { printf '\n== %s\n' "$*" >&2; }
die() { printf 'bench/firmware/run.sh: %s\n' "$*" >&2; exit 1; }

# --- 1. tools -----------------------------------------------------------------------------------
need_apt=()
command -v "$QEMU" >/dev/null || need_apt+=(qemu-system-arm)
command -v "$CC_ARM" >/dev/null || need_apt+=(gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi)
if ((${#need_apt[@]})); then
  [[ -z "${NO_INSTALL:-}" ]] || die "missing: ${need_apt[*]} (NO_INSTALL is set)"
  say "installing ${need_apt[*]}"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need_apt[@]}"; } >&2 \
    || die "could not install ${need_apt[*]} (apt-get as root is needed); nothing was measured"
fi
if ! rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
  [[ -z "${NO_INSTALL:-}" ]] || die "missing: rust target $TARGET (NO_INSTALL is set)"
  rustup target add "$TARGET" >&2 || die "could not add the rust target $TARGET; nothing was measured"
fi
mkdir -p "$BUILD"

# --- 2. the Rust images -------------------------------------------------------------------------
build_rust() { # CORE CPU FEATURES...
  local core="$1" cpu="$2"; shift 2
  say "Rust image for the $cpu"
  (cd "$HERE/image" && RUSTFLAGS="-C target-cpu=$cpu" cargo build --release --locked -q \
     --target "$TARGET" --target-dir "$TARGET_DIR" "$@") >&2
  cp "$TARGET_DIR/$TARGET/release/dynsimp-fw-measure" "$BUILD/rust-$core.elf"
}
build_rust m4 cortex-m4
build_rust m7 cortex-m7 --features m7

count() { # NAME MACHINE CORE HARNESS
  say "counting $1 on $2"
  python3 "$HERE/count.py" --elf "$BUILD/$1.elf" --machine "$2" --core "$3" --harness "$4" \
    --qemu "$QEMU" --out "$BUILD/$1.json" >&2
}
count rust-m4 mps2-an386 m4 "$RUST_HARNESS"
count rust-m7 mps2-an500 m7 "$RUST_HARNESS"

# --- 3. Pinocchio's CasADi-generated C of the KR500 ----------------------------------------------
say "CasADi-generated C (bench/pinocchio/run.sh with CASADI_C_ONLY=1)"
CASADI_C_ONLY=1 "$ROOT/bench/pinocchio/run.sh" >&2
CASADI="$ROOT/bench/pinocchio/build"
[[ -f "$CASADI/pin_casadi.c" ]] || die "bench/pinocchio wrote no pin_casadi.c"
python3 "$HERE/tables.py" --states-header "$BUILD/rust-m7.json" "$BUILD/states.h"

build_c() { # CORE FLAGS...
  local core="$1"; shift
  say "CasADi C image for the $core: $CC_ARM $*"
  "$CC_ARM" "$@" -mthumb -ffunction-sections -fdata-sections -nostartfiles -specs=nosys.specs \
    -I"$CASADI" -I"$BUILD" -T "$HERE/link.x" -Wl,--gc-sections \
    "$HERE/start.S" "$HERE/casadi/main.c" "$CASADI/pin_casadi.c" -lm -o "$BUILD/casadi-$core.elf"
}
build_c m4 -O2 -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard \
  -Dcasadi_real=float -fsingle-precision-constant -include "$HERE/casadi/single.h"
build_c m7 -O2 -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard
count casadi-m4 mps2-an386 m4 "$C_HARNESS"
count casadi-m7 mps2-an500 m7 "$C_HARNESS"

# --- 4. the tables -------------------------------------------------------------------------------
say "tables"
python3 "$HERE/tables.py" --m4 "$BUILD/rust-m4.json" --m7 "$BUILD/rust-m7.json" \
  --c-m4 "$BUILD/casadi-m4.json" --c-m7 "$BUILD/casadi-m7.json" | tee "$BUILD/tables.md"
