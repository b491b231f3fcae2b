#!/usr/bin/env bash
# demfat's explicit step and LAMMPS on the same lattice (the article's
# plate, d = 2 mm: 2726 discs, 7961 contacts), in the same minutes, on 1 and
# 2 cores. LAMMPS runs when `lmp` is installed (Debian: apt install lammps);
# its two-core run uses mpirun. Prints a table of ms per step.
#
#   benches/side_by_side.sh            (STEPS=20000 LAMMPS steps by default)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${STEPS:-20000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo run --release --quiet --example lammps_plate -- "$work/plate.data"
cargo bench --bench explicit -- 'motion only|damage every step$' > "$work/bench.log" 2>&1
median() {
    python3 -c 'import json, sys; print("%.3f" % (json.load(open(sys.argv[1]))["median"]["point_estimate"] / 1e8))' \
        "target/criterion/explicit d=2mm, 100 steps/$1/new/estimates.json"
}
lammps() {
    local procs=$1 run=(lmp)
    if [ "$procs" -gt 1 ]; then
        local root=()
        [ "$(id -u)" -eq 0 ] && root=(--allow-run-as-root)
        run=(mpirun "${root[@]}" -np "$procs" lmp)
    fi
    (cd "$work" && "${run[@]}" -in "$OLDPWD/benches/lammps/plate.in" -var data plate.data \
        -var steps "$steps" -log none -screen none -echo none) > /dev/null
    (cd "$work" && "${run[@]}" -in "$OLDPWD/benches/lammps/plate.in" -var data plate.data \
        -var steps "$steps" -log log.lammps) > /dev/null
    awk '/^Loop time of/ { printf "%.3f", 1000 * $4 / $9 }' "$work/log.lammps"
}
echo "| ms a step (median) | 1 core | 2 cores |"
echo "|---|---|---|"
echo "| demfat, motion only (normal and tangential springs, dashpots, rotations) | $(median '1 thread(s), motion only') | $(median '2 thread(s), motion only') |"
echo "| demfat, damage every step | $(median '1 thread(s), damage every step') | $(median '2 thread(s), damage every step') |"
if command -v lmp > /dev/null; then
    echo "| LAMMPS, harmonic bonds (central springs only), $steps steps | $(lammps 1) | $(lammps 2) |"
else
    echo "(LAMMPS not installed: apt install lammps)"
fi
