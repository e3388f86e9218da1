#!/usr/bin/env bash
# Measures docs/rcrs.md's tables "Against the in-process run": on the Kobe and Montreal presets,
# seeds 1 to 3, 300 steps, the built-in rules, the score and the civilians alive and saved of
# `rescue run` beside those of `rescue kernel` with `rescue team`, once with the bandwidth
# shared as rcrs-server counts it and once with each sender given the whole of it. Prints the
# two tables in Markdown.
#
# Needs the release build (cargo build --release -p rescue) and Python 3 for reading the JSON;
# RESCUE, PYTHON and SEEDS override where they are and the seeds. The kernel waits up to 30 s a
# step and steps as soon as every agent has acted, so the figures do not depend on the
# machine's speed; a Kobe run over the protocol takes a minute or two.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rescue=${RESCUE:-$root/target/release/rescue}
python=${PYTHON:-python3}
seeds=${SEEDS:-1 2 3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

[ -x "$rescue" ] || { echo "not found: $rescue (see the comment at the top of $0)" >&2; exit 2; }

# "score, alive, saved" and the score alone, from a summary object on the last line of FILE.
figures() { # FILE
    tail -1 "$1" | "$python" -c 'import json, sys
line = json.load(sys.stdin)
s = line.get("summary", line)
score, alive, saved = s["score"], s["civilians_alive"], s["civilians_saved"]
print(f"{score:.2f}, {alive}, {saved}|{score}")'
}

for bandwidth in shared per-sender; do
    echo
    echo "bandwidth: $bandwidth"
    echo
    echo "| preset | seed | \`rescue run\`: score, alive, saved | kernel + team: score, alive, saved | score |"
    echo "|---|---|---|---|---|"
    for preset in kobe montreal; do
        for seed in $seeds; do
            out=$work/$preset-$seed-$bandwidth
            "$rescue" run --preset "$preset" --seed "$seed" --steps 300 --bandwidth "$bandwidth" --json > "$out.run"
            "$rescue" kernel --preset "$preset" --seed "$seed" --steps 300 --port 0 --json \
                --think-ms 30000 --step-when-ready --bandwidth "$bandwidth" > "$out.kernel" 2> "$out.err" &
            kernel=$!
            until grep -q "listening on" "$out.err"; do sleep 0.1; done
            port=$(sed -n 's/^kernel: listening on .*:\([0-9]*\)$/\1/p' "$out.err" | head -1)
            "$rescue" team --port "$port" --bandwidth "$bandwidth" > "$out.team" 2>&1
            wait "$kernel"
            run=$(figures "$out.run")
            kernel=$(figures "$out.kernel")
            change=$("$python" -c "a, b = ${run#*|}, ${kernel#*|}; print(f'{(b - a) / a * 100:+.1f}%')")
            echo "| $preset | $seed | ${run%|*} | ${kernel%|*} | $change |"
        done
    done
done
