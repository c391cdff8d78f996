#!/usr/bin/env bash
# dynsimp vs Pinocchio, side by side in one run (by hand; not part of CI). See README.md.
# Last, eq1.py checks the rest of Eq. (1) (G, C, the tool Jacobian, friction, forward
# dynamics, the regressor W against computeJointTorqueRegressor) against Pinocchio's Python
# bindings.
#
#   bench/pinocchio/run.sh                 everything: Pinocchio C++, the CasADi variant, dynsimp's criterion bench
#   NO_CASADI=1 bench/pinocchio/run.sh     without the CasADi-generated variant
#   NO_CRITERION=1 bench/pinocchio/run.sh  Pinocchio only (no `cargo bench`)
#   CASADI_C_ONLY=1 bench/pinocchio/run.sh only writes build/pin_casadi.c (for bench/firmware)
#   NO_DERIVATIVES=1 bench/pinocchio/run.sh without the derivative rows (derivatives.py)
#
# Other knobs (environment): ROBOT (robot file, default robots/kuka_kr500_2mt.toml),
# RUST_NATIVE (RUSTFLAGS of the criterion build, default "-C target-cpu=native" like the C
# side's -march=native), NATIVE_TARGET (its target directory, default target/native),
# STATES (1024), NCHECK (16 states checked against `dynsimp eval`), SECONDS_PER_FN (2, for the
# C++ timing of each function), CRITERION_ARGS (default "--warm-up-time 1 --measurement-time 3"),
# PYTHON (python3, >= 3.11), PIN_SPEC / EIGEN_SPEC / CASADI_SPEC (pip requirement specifiers).
#
# Idempotent: the virtual environment (bench/pinocchio/.venv) and the programs under
# bench/pinocchio/build/ are reused while their sources and flags are unchanged.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
VENV="$HERE/.venv"

ROBOT="${ROBOT:-robots/kuka_kr500_2mt.toml}"
STATES="${STATES:-1024}"
NCHECK="${NCHECK:-16}"
SECONDS_PER_FN="${SECONDS_PER_FN:-2}"
CRITERION_ARGS="${CRITERION_ARGS:---warm-up-time 1 --measurement-time 3}"
PYTHON="${PYTHON:-python3}"
PIN_SPEC="${PIN_SPEC:-pin==4.1.0}"
EIGEN_SPEC="${EIGEN_SPEC:-cmeel-eigen==3.4.1}"
CASADI_SPEC="${CASADI_SPEC:-casadi==3.8.2}"
NO_CASADI="${NO_CASADI:-}"
NO_CRITERION="${NO_CRITERION:-}"
CASADI_C_ONLY="${CASADI_C_ONLY:-}"
NO_DERIVATIVES="${NO_DERIVATIVES:-}"
DERIVATIVES_JSON="${DERIVATIVES_JSON:-}"
RUST_NATIVE="${RUST_NATIVE:--C target-cpu=native}"
NATIVE_TARGET="${NATIVE_TARGET:-$ROOT/target/native}"

CXX="${CXX:-g++}"
CC="${CC:-gcc}"
OPT=(-O3 -march=native -DNDEBUG)
# What pinocchio's CMake targets would add (lib/cmake/pinocchio/pinocchioTargets.cmake), less
# PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: the algorithms are instantiated in our own -O3
# -march=native translation unit, not taken from the wheel's generic shared library.
PIN_DEFS=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
          -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12)

say() { printf '\n== %s\n' "$*"; }
die() { printf 'run.sh: %s\n' "$*" >&2; exit 1; }
[[ -z "$CASADI_C_ONLY" || -z "$NO_CASADI" ]] || die "CASADI_C_ONLY and NO_CASADI exclude each other"

# needs_build OUTPUT FLAGS INPUT...: true when OUTPUT is missing, older than an input, or was
# built with other flags (recorded in OUTPUT.flags).
needs_build() {
  local out="$1" flags="$2"; shift 2
  [[ -e "$out" && -e "$out.flags" ]] || return 0
  [[ "$(cat "$out.flags")" == "$flags" ]] || return 0
  local f
  for f in "$@"; do [[ "$f" -nt "$out" ]] && return 0; done
  return 1
}

cd "$ROOT"
[[ -f "$ROBOT" ]] || die "no robot file $ROBOT"
mkdir -p "$BUILD"
command -v "$CXX" >/dev/null || die "no C++ compiler ($CXX)"
command -v cargo >/dev/null || die "no cargo"

# --- 1. the virtual environment -----------------------------------------------------------
say "Python environment ($VENV)"
if [[ ! -x "$VENV/bin/python" ]]; then
  "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))' \
    || die "$PYTHON is older than 3.11 (tomllib is needed); set PYTHON"
  "$PYTHON" -m venv "$VENV"
fi
PY="$VENV/bin/python"
PIP=("$PY" -m pip --disable-pip-version-check -q)
want=("$PIN_SPEC" "$EIGEN_SPEC")
[[ -n "$NO_CASADI" ]] || want+=("$CASADI_SPEC")
# pip install is a no-op when satisfied, but asks the index; skip it when the stamp matches.
stamp="$VENV/.dynsimp-installed"
if [[ ! -f "$stamp" || "$(cat "$stamp")" != "${want[*]}" ]]; then
  "${PIP[@]}" install "${want[@]}"
  printf '%s' "${want[*]}" > "$stamp"
fi
"$PY" -m pip --disable-pip-version-check list 2>/dev/null | grep -Ei '^(pin|libpinocchio|cmeel-eigen|cmeel-boost|casadi) ' || true

SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])')"
PREFIX="$SITE/cmeel.prefix"
[[ -f "$PREFIX/include/pinocchio/config.hpp" ]] || die "no Pinocchio headers under $PREFIX/include"
[[ -d "$PREFIX/include/eigen3/Eigen" ]] || die "no Eigen under $PREFIX/include/eigen3 ($EIGEN_SPEC)"
INC=(-I"$PREFIX/include" -I"$PREFIX/include/eigen3")

# --- 2. the robot, from dynsimp's parser --------------------------------------------------
say "Robot model ($ROBOT) and $STATES random states of its workspace box"
cargo build --release -q -p dynsimp-codegen --bin dynsimp
DYNSIMP="$ROOT/target/release/dynsimp"
[[ -x "$DYNSIMP" ]] || die "cargo built no $DYNSIMP"
"$DYNSIMP" model "$ROBOT" --json > "$BUILD/model.json.tmp"
mv "$BUILD/model.json.tmp" "$BUILD/model.json"
ROBOT_NAME="$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["robot"])' "$BUILD/model.json")"
"$PY" "$HERE/prepare.py" --model-json "$BUILD/model.json" --robot "$ROBOT" --out-dir "$BUILD" \
  --n "$STATES" --ncheck "$NCHECK" --dynsimp "$DYNSIMP"

# --- 3. Pinocchio C++ ---------------------------------------------------------------------
if [[ -z "$CASADI_C_ONLY" ]]; then
say "Pinocchio C++ timing program ($CXX ${OPT[*]})"
flags="$CXX -std=c++17 ${OPT[*]} ${PIN_DEFS[*]} ${INC[*]}"
if needs_build "$BUILD/timing" "$flags" "$HERE/timing.cpp" "$HERE/model.hpp" "$HERE/timer.hpp"; then
  echo "compiling timing.cpp (header-only Pinocchio: a minute or two) ..."
  "$CXX" -std=c++17 "${OPT[@]}" "${PIN_DEFS[@]}" "${INC[@]}" -w \
    "$HERE/timing.cpp" -o "$BUILD/timing.tmp"
  mv "$BUILD/timing.tmp" "$BUILD/timing"
  printf '%s' "$flags" > "$BUILD/timing.flags"
else
  echo "reusing $BUILD/timing"
fi
"$BUILD/timing" "$BUILD/model.txt" "$BUILD/states.txt" "$BUILD/pin_check.json" "$NCHECK" "$SECONDS_PER_FN" \
  > "$BUILD/pin_timing.json"
cat "$BUILD/pin_timing.json"
fi

# --- 4. optional: Pinocchio traced through CasADi, generated C ------------------------------
rm -f "$BUILD/casadi_timing.json" "$BUILD/casadi_check.json" "$BUILD/casadi_ops.json"
if [[ -z "$NO_CASADI" ]]; then
  say "CasADi-generated C variant"
  CAS="$SITE/casadi"
  [[ -f "$CAS/include/casadi/casadi.hpp" ]] || die "no CasADi C++ headers under $CAS/include"
  # The generator only traces; it needs no optimisation (and compiles faster without).
  flags="$CXX -std=c++17 -O0 ${PIN_DEFS[*]} ${INC[*]} -I$CAS/include -L$CAS -lcasadi"
  if needs_build "$BUILD/gen_casadi" "$flags" "$HERE/gen_casadi.cpp" "$HERE/model.hpp"; then
    echo "compiling gen_casadi.cpp (a minute or two) ..."
    "$CXX" -std=c++17 -O0 "${PIN_DEFS[@]}" "${INC[@]}" -I"$CAS/include" -w \
      "$HERE/gen_casadi.cpp" -o "$BUILD/gen_casadi.tmp" -L"$CAS" -lcasadi -Wl,-rpath,"$CAS"
    mv "$BUILD/gen_casadi.tmp" "$BUILD/gen_casadi"
    printf '%s' "$flags" > "$BUILD/gen_casadi.flags"
  else
    echo "reusing $BUILD/gen_casadi"
  fi
  # Regenerate the C when the generator or the robot changed (prepare.py rewrites model.txt
  # on every run, so compare its content with the copy kept beside the generated C).
  if [[ ! -f "$BUILD/pin_casadi.c" || ! -f "$BUILD/pin_casadi.ops.json" || "$BUILD/gen_casadi" -nt "$BUILD/pin_casadi.c" ]] \
     || ! cmp -s "$BUILD/model.txt" "$BUILD/pin_casadi.model.txt"; then
    "$BUILD/gen_casadi" "$BUILD/model.txt" "$BUILD" > "$BUILD/casadi_ops.json.tmp"
    mv "$BUILD/casadi_ops.json.tmp" "$BUILD/pin_casadi.ops.json"
    cp "$BUILD/model.txt" "$BUILD/pin_casadi.model.txt"
  else
    echo "reusing $BUILD/pin_casadi.c"
  fi
  cp "$BUILD/pin_casadi.ops.json" "$BUILD/casadi_ops.json"
  cat "$BUILD/casadi_ops.json"
  if [[ -n "$CASADI_C_ONLY" ]]; then
    echo "CASADI_C_ONLY: $BUILD/pin_casadi.c written; stopping here"
    exit 0
  fi
  flags="$CC ${OPT[*]} / $CXX -std=c++17 ${OPT[*]}"
  if needs_build "$BUILD/timing_casadi" "$flags" "$BUILD/pin_casadi.c" "$BUILD/pin_casadi.h" \
       "$HERE/timing_casadi.cpp" "$HERE/timer.hpp"; then
    "$CC" "${OPT[@]}" -c "$BUILD/pin_casadi.c" -o "$BUILD/pin_casadi.o"
    "$CXX" -std=c++17 "${OPT[@]}" -I"$PREFIX/include/eigen3" -I"$BUILD" \
      "$HERE/timing_casadi.cpp" "$BUILD/pin_casadi.o" -o "$BUILD/timing_casadi.tmp"
    mv "$BUILD/timing_casadi.tmp" "$BUILD/timing_casadi"
    printf '%s' "$flags" > "$BUILD/timing_casadi.flags"
  fi
  NQ="$(head -n1 "$BUILD/model.txt" | cut -d' ' -f1)"
  "$BUILD/timing_casadi" "$NQ" "$BUILD/states.txt" "$BUILD/casadi_check.json" "$NCHECK" "$SECONDS_PER_FN" \
    > "$BUILD/casadi_timing.json"
  cat "$BUILD/casadi_timing.json"
fi

# --- 4b. the derivative rows: Pinocchio's analytical derivatives and CasADi's Jacobians ----
rm -f "$BUILD/derivatives_check.json" "$BUILD/casadi_derivatives_check.json" "$BUILD/casadi_derivatives_timing.json"
if [[ -z "$NO_DERIVATIVES" ]]; then
  say "Derivatives: Pinocchio C++ computeRNEADerivatives / computeABADerivatives ($CXX ${OPT[*]})"
  flags="$CXX -std=c++17 ${OPT[*]} ${PIN_DEFS[*]} ${INC[*]}"
  if needs_build "$BUILD/derivatives" "$flags" "$HERE/derivatives.cpp" "$HERE/model.hpp" "$HERE/timer.hpp"; then
    echo "compiling derivatives.cpp (header-only Pinocchio: a few minutes) ..."
    "$CXX" -std=c++17 "${OPT[@]}" "${PIN_DEFS[@]}" "${INC[@]}" -w \
      "$HERE/derivatives.cpp" -o "$BUILD/derivatives.tmp"
    mv "$BUILD/derivatives.tmp" "$BUILD/derivatives"
    printf '%s' "$flags" > "$BUILD/derivatives.flags"
  fi
  "$BUILD/derivatives" "$BUILD/model.txt" "$BUILD/states.txt" "$BUILD/derivatives_check.json" "$NCHECK" \
    "$SECONDS_PER_FN" > "$BUILD/derivatives_timing.json"
  cat "$BUILD/derivatives_timing.json"
  if [[ -z "$NO_CASADI" ]]; then
    say "Derivatives: CasADi-generated C of the Jacobians of rnea, aba and gravity"
    flags="$CXX -std=c++17 -O0 ${PIN_DEFS[*]} ${INC[*]} -I$CAS/include -L$CAS -lcasadi"
    if needs_build "$BUILD/gen_casadi_derivatives" "$flags" "$HERE/gen_casadi_derivatives.cpp" "$HERE/model.hpp"; then
      echo "compiling gen_casadi_derivatives.cpp (a minute or two) ..."
      "$CXX" -std=c++17 -O0 "${PIN_DEFS[@]}" "${INC[@]}" -I"$CAS/include" -w \
        "$HERE/gen_casadi_derivatives.cpp" -o "$BUILD/gen_casadi_derivatives.tmp" -L"$CAS" -lcasadi -Wl,-rpath,"$CAS"
      mv "$BUILD/gen_casadi_derivatives.tmp" "$BUILD/gen_casadi_derivatives"
      printf '%s' "$flags" > "$BUILD/gen_casadi_derivatives.flags"
    fi
    if [[ ! -f "$BUILD/pin_casadi_derivatives.c" || "$BUILD/gen_casadi_derivatives" -nt "$BUILD/pin_casadi_derivatives.c" ]] \
       || ! cmp -s "$BUILD/model.txt" "$BUILD/pin_casadi_derivatives.model.txt"; then
      "$BUILD/gen_casadi_derivatives" "$BUILD/model.txt" "$BUILD" > "$BUILD/casadi_derivatives_ops.json.tmp"
      mv "$BUILD/casadi_derivatives_ops.json.tmp" "$BUILD/casadi_derivatives_ops.json"
      cp "$BUILD/model.txt" "$BUILD/pin_casadi_derivatives.model.txt"
    fi
    cat "$BUILD/casadi_derivatives_ops.json"
    # the same compiler and flags as the CasADi rows above
    flags="$CC ${OPT[*]} / $CXX -std=c++17 ${OPT[*]}"
    if needs_build "$BUILD/timing_casadi_derivatives" "$flags" "$BUILD/pin_casadi_derivatives.c" \
         "$BUILD/pin_casadi_derivatives.h" "$HERE/timing_casadi_derivatives.cpp" "$HERE/timer.hpp"; then
      "$CC" "${OPT[@]}" -c "$BUILD/pin_casadi_derivatives.c" -o "$BUILD/pin_casadi_derivatives.o"
      "$CXX" -std=c++17 "${OPT[@]}" -I"$PREFIX/include/eigen3" -I"$BUILD" \
        "$HERE/timing_casadi_derivatives.cpp" "$BUILD/pin_casadi_derivatives.o" -o "$BUILD/timing_casadi_derivatives.tmp"
      mv "$BUILD/timing_casadi_derivatives.tmp" "$BUILD/timing_casadi_derivatives"
      printf '%s' "$flags" > "$BUILD/timing_casadi_derivatives.flags"
    fi
    NQ="$(head -n1 "$BUILD/model.txt" | cut -d' ' -f1)"
    "$BUILD/timing_casadi_derivatives" "$NQ" "$BUILD/states.txt" "$BUILD/casadi_derivatives_check.json" "$NCHECK" \
      "$SECONDS_PER_FN" > "$BUILD/casadi_derivatives_timing.json"
    cat "$BUILD/casadi_derivatives_timing.json"
  fi
fi

# --- 5. the same M, H, G and forward dynamics? --------------------------------------------
say "dynsimp eval at the first $NCHECK states (exact model)"
"$DYNSIMP" eval "$ROBOT" --states "$BUILD/states.json" --fields all > "$BUILD/dynsimp_eval.json.tmp"
mv "$BUILD/dynsimp_eval.json.tmp" "$BUILD/dynsimp_eval.json"

# --- 6. dynsimp's criterion benchmark -------------------------------------------------------
STAMP="$BUILD/criterion.stamp"
CRIT_OPTS=(--since "$STAMP")
if [[ -n "$NO_CRITERION" ]]; then
  CRIT_OPTS=(--no-criterion)
else
  say "dynsimp criterion benchmark: cargo bench --bench generated -- $CRITERION_ARGS $ROBOT_NAME (RUSTFLAGS=$RUST_NATIVE)"
  touch "$STAMP"
  # The generated modules are large; rustc has overflowed its default stack on them at -O3
  # (its own advice: RUST_MIN_STACK=16777216).
  export RUST_MIN_STACK="${RUST_MIN_STACK:-67108864}"
  # shellcheck disable=SC2086  # CRITERION_ARGS is a list of words
  # The same target as the C side (-march=native): the generated code's fused multiply-adds
  # and AVX encodings are on only when the build targets them. Its own target directory keeps
  # the default build's cache intact.
  if ! RUSTFLAGS="$RUST_NATIVE" CARGO_TARGET_DIR="$NATIVE_TARGET" \
       cargo bench --bench generated -- $CRITERION_ARGS "$ROBOT_NAME" 2>&1 | tee "$BUILD/criterion.log" \
       | grep -E 'time:|^[[:alnum:]_]+/[^ ]+'; then
    echo "run.sh: cargo bench --bench generated failed or printed nothing (see $BUILD/criterion.log);" \
         "the table shows Pinocchio alone" >&2
  fi
fi

# --- 7. the table ---------------------------------------------------------------------------
CPU="$(grep -m1 'model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//' || true)"
MACHINE="$(nproc) cores, ${CPU:-unknown CPU}, $("$CXX" --version | head -n1), $(rustc --version)"
say "Results"
"$PY" "$HERE/compare.py" --build-dir "$BUILD" --robot "$ROBOT_NAME" \
  --criterion-dir "$NATIVE_TARGET/criterion" "${CRIT_OPTS[@]}" \
  --generated "$ROOT/generated/$ROBOT_NAME/mod.rs" --machine "$MACHINE"

# --- 7b. the derivative rows ---------------------------------------------------------------
if [[ -z "$NO_DERIVATIVES" ]]; then
  say "Derivatives: agreement and timing"
  # dynsimp's values: `dynsimp eval`'s when it prints the derivatives, else DERIVATIVES_JSON
  DERIV_OPTS=()
  if grep -q '"dtau_dq"' "$BUILD/dynsimp_eval.json"; then
    DERIV_OPTS=(--dynsimp "$BUILD/dynsimp_eval.json")
  elif [[ -n "$DERIVATIVES_JSON" ]]; then
    DERIV_OPTS=(--dynsimp "$DERIVATIVES_JSON")
  fi
  [[ -n "$NO_CRITERION" ]] || DERIV_OPTS+=(--criterion-dir "$NATIVE_TARGET/criterion" --since "$STAMP")
  "$PY" "$HERE/derivatives.py" --build-dir "$BUILD" --robot "$ROBOT_NAME" --robot-file "$ROBOT" \
    --machine "$MACHINE" "${DERIV_OPTS[@]}"
fi

# --- 8. the rest of Eq. (1): G, C, the tool Jacobian, friction, forward dynamics, regressor --
say "Eq. (1) beyond M and H (eq1.py: G, C, J, friction, forward dynamics, regressor vs Pinocchio in Python)"
"$PY" "$HERE/eq1.py" --dynsimp "$DYNSIMP" --robot "$ROBOT" --work-dir "$BUILD/eq1"
