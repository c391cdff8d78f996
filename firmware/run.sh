#!/usr/bin/env bash
# Builds a firmware image and runs it in QEMU, its report on stdout:
#   firmware/run.sh mps2-an386    Cortex-M4F, the f32 module
#   firmware/run.sh mps2-an500    Cortex-M7 with a double-precision FPU, the f64 top level
# Installs what it needs (the Rust target, QEMU) and stops with a message naming what is
# missing when it cannot. check.sh sources it for the same steps.
set -euo pipefail

FIRMWARE_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
TARGET=thumbv7em-none-eabihf
# QEMU finishes a report in about a second; this only keeps a broken image from hanging
QEMU_TIMEOUT=${QEMU_TIMEOUT:-120}

# stops with the reason (check.sh turns it into "firmware check not run: <reason>")
missing() {
  echo "firmware: $1" >&2
  exit 3
}

# the privilege to install system packages: root, or sudo without a password
as_root() {
  if [ "$(id -u)" = 0 ]; then
    "$@"
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    sudo -n "$@"
  else
    return 1
  fi
}

ensure_tools() {
  command -v cargo >/dev/null || missing "cargo is not installed (https://rustup.rs)"
  if ! rustup target list --installed 2>/dev/null | grep -qx "$TARGET"; then
    command -v rustup >/dev/null || missing "the Rust target $TARGET is missing and rustup is not installed to add it"
    echo "firmware: rustup target add $TARGET" >&2
    rustup target add "$TARGET" >&2 || missing "rustup target add $TARGET failed"
  fi
  if ! command -v qemu-system-arm >/dev/null; then
    command -v apt-get >/dev/null || missing "qemu-system-arm is not installed (and there is no apt-get to install it)"
    echo "firmware: apt-get install -y qemu-system-arm" >&2
    { as_root apt-get update && as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y qemu-system-arm; } >&2 \
      || missing "qemu-system-arm is not installed and apt-get install -y qemu-system-arm failed (needs root)"
  fi
  for machine in mps2-an386 mps2-an500; do
    qemu-system-arm -M help | grep -q "^$machine " \
      || missing "this qemu-system-arm has no machine $machine (QEMU 6.0 or later has it)"
  done
}

# the code generation flags of each core (the target's default is a generic ARMv7E-M with a
# single-precision FPU; cortex-m7 brings the double-precision FPv5-D16)
cpu_of() {
  case "$1" in
    mps2-an386) echo cortex-m4 ;;
    mps2-an500) echo cortex-m7 ;;
    *) echo "firmware: unknown board $1 (mps2-an386 or mps2-an500)" >&2; exit 2 ;;
  esac
}

# builds the image of board $1 and prints its path
build_image() {
  local board=$1 cpu
  cpu=$(cpu_of "$board")
  (cd "$FIRMWARE_DIR" && cargo build --release --locked --target "$TARGET" \
    --features "$board" --bin "$board" \
    --config "target.$TARGET.rustflags = [\"-C\", \"target-cpu=$cpu\"]" >&2)
  echo "$FIRMWARE_DIR/target/$TARGET/release/$board"
}

# runs image $2 on board $1; the report goes to stdout, QEMU's exit status is the image's
run_image() {
  timeout "$QEMU_TIMEOUT" qemu-system-arm -M "$1" -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -kernel "$2"
}

if [ "${BASH_SOURCE[0]}" = "$0" ]; then
  board=${1:-}
  [ -n "$board" ] || { echo "usage: firmware/run.sh mps2-an386|mps2-an500" >&2; exit 2; }
  cpu_of "$board" >/dev/null
  ensure_tools
  image=$(build_image "$board")
  run_image "$board" "$image"
fi
