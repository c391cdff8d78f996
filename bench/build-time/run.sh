#!/usr/bin/env bash
# What a controller crate pays to use dynsimp-codegen as a build-dependency (by hand; not part
# of CI): the cold `cargo build --release` of a minimal crate outside the workspace that
# generates ROBOT (default robots/kuka_kr500_2mt.toml) from its build.rs and includes it, and
# how long its build script runs.
#
#   bench/build-time/run.sh                  the working tree
#   bench/build-time/run.sh REV              the generator of revision REV (a git worktree)
#
# Knobs (environment): ROBOT; BUILD_OVERRIDE=1 adds `[profile.release.build-override]
# opt-level = 3`, which optimises the generator inside build scripts (cargo builds
# build-dependencies unoptimised by default).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
ROBOT="${ROBOT:-robots/kuka_kr500_2mt.toml}"
WORK="$ROOT/target/build-time"
cd "$ROOT"
mkdir -p "$WORK"

src="$ROOT"
if [[ $# -ge 1 ]]; then
  src="$WORK/tree"
  git worktree remove --force "$src" 2>/dev/null || true
  git worktree add --detach "$src" "$1" >/dev/null
fi
# the lean dependency where the revision has the feature, the whole crate otherwise
features=""
grep -q '^cli = ' "$src/codegen/Cargo.toml" && features=", default-features = false"

crate="$WORK/controller"
rm -rf "$crate"; mkdir -p "$crate/src"
cp "$src/Cargo.lock" "$crate/Cargo.lock"
override=""
[[ -n "${BUILD_OVERRIDE:-}" ]] && override=$'\n[profile.release.build-override]\nopt-level = 3\n'
cat > "$crate/Cargo.toml" <<TOML
[package]
name = "controller"
version = "0.0.0"
edition = "2021"
publish = false

[dependencies]
libm = "0.2"

[build-dependencies]
dynsimp-codegen = { path = "$src/codegen"$features }
$override
[workspace]
TOML
cat > "$crate/build.rs" <<RS
fn main() {
    let start = std::time::Instant::now();
    if let Err(e) = dynsimp_codegen::Builder::new("$src/$ROBOT").generate() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
    let out = std::env::var("OUT_DIR").unwrap();
    std::fs::write(format!("{out}/generation_seconds"), format!("{:.2}", start.elapsed().as_secs_f64())).unwrap();
}
RS
name="$(basename "$ROBOT" .toml)"
cat > "$crate/src/lib.rs" <<RS
#![no_std]
#[allow(clippy::all, dead_code)]
pub mod robot {
    include!(concat!(env!("OUT_DIR"), "/$name.rs"));
}
RS
start=$(date +%s.%N)
(cd "$crate" && cargo build --release -q)
end=$(date +%s.%N)
gen="$(cat "$crate"/target/release/build/controller-*/out/generation_seconds)"
echo "generator: ${1:-working tree}; build-override: ${BUILD_OVERRIDE:-no}"
printf 'cold build of the controller crate: %.1f s; its build script generated %s in %s s\n' \
  "$(echo "$end - $start" | bc)" "$ROBOT" "$gen"
if [[ $# -ge 1 ]]; then git worktree remove --force "$src"; fi
