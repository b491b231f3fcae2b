#!/usr/bin/env bash
# demfat's explicit step and LAMMPS on the same lattice (the article's
# plate, d = 2 mm: 2726 discs, 7961 contacts), in the same minutes, on 1 and
# 2 cores. LAMMPS runs when `lmp` is installed (Debian: apt install lammps);
# its two-core run uses mpirun. The two codes take turns for ROUNDS rounds
# (one round: demfat's benches, then LAMMPS on 1 and on 2 cores), so that a
# change in the host's speed reaches both. Prints each round, then a table
# of the median and the range over the rounds, in ms per step.
#
#   benches/side_by_side.sh     (ROUNDS=5 rounds, STEPS=20000 LAMMPS steps by default)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${STEPS:-20000}
rounds=${ROUNDS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo run --release --quiet --example lammps_plate -- "$work/plate.data"
cargo bench --bench explicit --no-run > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }
median() {
    python3 -c 'import json, sys; print("%.4f" % (json.load(open(sys.argv[1]))["median"]["point_estimate"] / 1e8))' \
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
    awk '/^Loop time of/ { printf "%.4f", 1000 * $4 / $9 }' "$work/log.lammps"
}
has_lammps=$(command -v lmp > /dev/null && echo 1 || echo 0)
echo "round: demfat motion 1 / 2 cores, damage every step 1 / 2, LAMMPS 1 / 2, demfat's general step 1 / 2 (ms a step)"
for r in $(seq "$rounds"); do
    cargo bench --bench explicit -- 'motion only|damage every step$|general step' > "$work/bench.log" 2>&1
    line="$(median '1 thread(s), motion only') $(median '2 thread(s), motion only')"
    line+=" $(median '1 thread(s), damage every step') $(median '2 thread(s), damage every step')"
    if [ "$has_lammps" = 1 ]; then
        line+=" $(lammps 1) $(lammps 2)"
    else
        line+=" - -"
    fi
    line+=" $(median '1 thread(s), motion only, general step') $(median '2 thread(s), motion only, general step')"
    echo "$r: $line"
    echo "$line" >> "$work/rounds"
done
python3 - "$work/rounds" "$rounds" "$steps" <<'EOF'
import statistics, sys
rounds = [line.split() for line in open(sys.argv[1])]
def cell(k):
    xs = [float(r[k]) for r in rounds if r[k] != "-"]
    if not xs:
        return "(LAMMPS not installed: apt install lammps)"
    return "%.3f (%.3f-%.3f)" % (statistics.median(xs), min(xs), max(xs))
print()
print("| ms a step, median (range) of %s rounds | 1 core | 2 cores |" % sys.argv[2])
print("|---|---|---|")
print("| demfat, motion only (normal and tangential springs, dashpots, rotations) | %s | %s |" % (cell(0), cell(1)))
print("| demfat, damage every step | %s | %s |" % (cell(2), cell(3)))
print("| LAMMPS, harmonic bonds (central springs only), %s steps | %s | %s |" % (sys.argv[3], cell(4), cell(5)))
print("| demfat, motion only, general step (any lattice) | %s | %s |" % (cell(6), cell(7)))
EOF
