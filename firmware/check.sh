#!/usr/bin/env bash
# The firmware check: builds both images, runs them in QEMU and compares their reports on
# the host (host-check: the same module built for the host, bit for bit, and the exact
# model within the module's bounds). Exits non-zero on any mismatch.
#
# Where the Rust target or QEMU cannot be installed it prints
# "firmware check not run: <reason>" and fails, unless FIRMWARE_CHECK=optional (then it
# exits 0).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/run.sh"

start=$SECONDS
reason=$( (ensure_tools) 2>&1 >/dev/null ) || {
  echo "firmware check not run: ${reason#firmware: }"
  [ "${FIRMWARE_CHECK:-}" = optional ] && exit 0
  exit 1
}

out="$FIRMWARE_DIR/target/check"
mkdir -p "$out"
(cd "$FIRMWARE_DIR" && cargo build --release --locked --features host-check --bin host-check >&2)
host_check="$FIRMWARE_DIR/target/release/host-check"

status=0
for board in mps2-an386 mps2-an500; do
  image=$(build_image "$board")
  precision=f32
  [ "$board" = mps2-an500 ] && precision=f64
  echo "firmware: $board ($precision): $(stat -c %s "$image") bytes of ELF" \
    "$(grep -aoE '__aeabi_d[a-z0-9]+' "$image" | sort -u | tr '\n' ' ' | sed 's/^./, soft double: &/')"
  if ! run_image "$board" "$image" >"$out/$board.txt"; then
    echo "firmware: $board: the image failed or timed out (output: $out/$board.txt)"
    status=1
    continue
  fi
  # the M7 image must use the double-precision FPU, not software double
  if grep -aqE '__aeabi_(dadd|dmul|ddiv)' "$image" && [ "$precision" = f64 ]; then
    echo "firmware: $board: software double-precision code linked (is target-cpu=cortex-m7 set?)"
    status=1
  fi
  "$host_check" "$precision" "$out/$board.txt" || status=1
done
echo "firmware check took $((SECONDS - start)) s"
exit $status
