#!/usr/bin/env bash
# Side-by-side per-call timing: otg-servo (examples/04_dynamics_timing.rs) vs Pinocchio's C++
# (tests/pinocchio_timing.cpp, compiled against the `pin` wheel), same URDF, same call pattern,
# run alternately ROUNDS times in one session; prints the medians and the ratio ours / Pinocchio.
# Needs: pip install pin cmeel-eigen; g++. Usage: [PROFILE=test-opt] bash tests/pinocchio_timing.sh [ROUNDS]
# (PROFILE: the cargo profile of our binary, default release; test-opt reuses `make test`'s build).
# CARGO_FLAGS: extra cargo flags, e.g. --no-default-features (the example needs no vision).
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
PROFILE=${PROFILE:-release}
OUT=target/pinocchio_timing
mkdir -p "$OUT"
PREFIX=$(python3 -c "import cmeel, os; print(os.path.join(os.path.dirname(os.path.dirname(cmeel.__file__)), 'cmeel.prefix'))")
if [ ! -x "$OUT/pinocchio_timing" ] || [ tests/pinocchio_timing.cpp -nt "$OUT/pinocchio_timing" ]; then
  echo "compiling tests/pinocchio_timing.cpp (a few minutes)..." >&2
  g++ -O3 -DNDEBUG -std=c++17 -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS \
    -DBOOST_FUSION_INVOKE_MAX_ARITY=12 -I"$PREFIX/include" -I"$PREFIX/include/eigen3" \
    tests/pinocchio_timing.cpp -o "$OUT/pinocchio_timing" -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" \
    -lpinocchio_default -lboost_serialization
fi
URDF=robots/kuka_lwr4/kuka_lwr4.urdf
python3 -c "import pinocchio as pin, sys; pin.buildModelFromUrdf(sys.argv[1]).saveToBinary(sys.argv[2])" "$URDF" "$OUT/lwr.bin"
cargo build --profile "$PROFILE" ${CARGO_FLAGS:-} --example 04_dynamics_timing >&2
: > "$OUT/ours.txt"; : > "$OUT/pin.txt"
for r in $(seq "$ROUNDS"); do
  "target/$PROFILE/examples/04_dynamics_timing" "$URDF" lwr_flange | grep -v '^#' >> "$OUT/ours.txt"
  "$OUT/pinocchio_timing" "$OUT/lwr.bin" lwr_flange >> "$OUT/pin.txt"
done
python3 - "$OUT/ours.txt" "$OUT/pin.txt" <<'PY'
import statistics, sys
def read(path, cols):
    d = {}
    for line in open(path):
        f = line.split()
        d.setdefault(f[0], []).append([float(x) for x in f[1:1 + cols]])
    return d
ours, pin = read(sys.argv[1], 4), read(sys.argv[2], 2)
print(f"| algorithm (LWR, 7 DOF) | otg-servo µs | Pinocchio C++ µs | ratio | otg-servo p99.9 / max µs |")
print("|---|---|---|---|---|")
for name in ours:
    o = statistics.median(r[0] for r in ours[name])
    p = statistics.median(r[0] for r in pin[name])
    w = max(r[2] for r in ours[name]), max(r[3] for r in ours[name])
    print(f"| {name} | {o:.3f} | {p:.3f} | {o / p:.2f} | {w[0]:.2f} / {w[1]:.1f} |")
PY
