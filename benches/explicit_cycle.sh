#!/usr/bin/env bash
# One 25 Hz cycle of the article's uncracked plate (d = 2 mm, imposed strain
# 1.25e-4, R = -1) in the explicit mode on all cores: the damage evaluated at
# every step, then on the strain-tolerance schedule. The wall time of a
# cycle is half the difference between runs of 4 and 2 cycles (the first
# cycle is a quarter period), each run REPEATS times and its shortest time
# taken, so that a slow spell of a shared host does not enter the
# difference. Prints a table with the fourth cycle's stiffness ratio and
# largest D against every step.
#
#   benches/explicit_cycle.sh          (TOLERANCES="0.0001 0.003" by default:
#                                      the default tolerance and a coarse one;
#                                      REPEATS=2)
set -euo pipefail
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cargo build --release --quiet
repeats=${REPEATS:-2}
run() { # $1: solver line, $2: cycles; prints the shortest wall time of the repeats, s
    sed -e 's/^kind = "quasistatic"/kind = "explicit"/' -e '/^jump = /d' -e '/^damage_tolerance/d' \
        -e "s/^max_cycles = .*/max_cycles = $2/" -e "s/^\[solver\]/[solver]\n$1/" \
        cases/uncracked_plate.toml > "$work/c.toml"
    local best=""
    for _ in $(seq "$repeats"); do
        target/release/demfat run "$work/c.toml" --out "$work/o$2" --quiet
        best=$(python3 -c 'import json, sys; t = json.load(open(sys.argv[1]))["wall_time_s"]
print(t if sys.argv[2] == "" else min(t, float(sys.argv[2])))' "$work/o$2/summary.json" "$best")
    done
    echo "$best"
}
row() { # the fourth cycle's row of history.csv: stiffness ratio, largest D
    awk -F, 'NR > 1 && $1 == 4 { print $2, $4 }' "$work/o4/history.csv"
}
echo "| damage | s a cycle | stiffness ratio at cycle 4 | largest D at cycle 4 |"
echo "|---|---|---|---|"
for t in every ${TOLERANCES:-0.0001 0.003}; do
    line="damage_interval = 1"
    [ "$t" != every ] && line="strain_tolerance = $t"
    two=$(run "$line" 2)
    four=$(run "$line" 4)
    read -r k d <<< "$(row)"
    name="every step"
    [ "$t" != every ] && name="strain tolerance $t"
    printf '| %s | %.1f | %.6f | %.6f |\n' "$name" "$(python3 -c "print(($four - $two) / 2)")" "$k" "$d"
done
