#!/usr/bin/env bash
# Measures the README's side-by-side table: on the Kobe and Montreal presets (one seed, 300
# steps), the score and the civilians alive and saved at the end of a `rescue kernel` run with
# no agents connected, with rcrs-core-python's bundled agents, and with `rescue team` on the
# untrained rules and on the rules trained by `rescue paper`. Prints the table in Markdown.
#
# Needs the release build (cargo build --release -p rescue) and the reference client's virtual
# environment, which .ci/run makes (target/rcrs-venv); RESCUE, RCRS_PYTHON, SHARED and SEED
# override where they are and the seed. The kernel gives agents 1,000 ms a step and steps as
# soon as all of them have acted, so a run with the reference agents takes a few minutes.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
rescue=${RESCUE:-$root/target/release/rescue}
python=${RCRS_PYTHON:-$root/target/rcrs-venv/bin/python}
shared=${SHARED:-$root/../shared}
seed=${SEED:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

for tool in "$rescue" "$python"; do
    [ -x "$tool" ] || { echo "not found: $tool (see the comment at the top of $0)" >&2; exit 2; }
done
"$rescue" paper "$shared/maps/test" --seeds "$seed" --rules-out "$work/rules" > /dev/null
cp "$root/rescue/app/rules/untrained.fs" "$work/rules/untrained.fs"
cp -r "$shared/rcrs/rcrs-core-python" "$work/client"

# The count of a preset's platoon agents, by kind, as the kernel will offer them.
count() { # PRESET FIELD
    "$rescue" gen-map --preset "$1" -o "$work/map-$1" > /dev/null
    "$rescue" map-info "$work/map-$1" --json | "$python" -c "import json,sys; print(json.load(sys.stdin)['$2'])"
}

# One kernel run of PRESET with WHO playing; prints "score | alive | saved".
run() { # PRESET WHO
    local preset=$1 who=$2 out="$work/$1-$2" start=300 client=
    [ "$who" = none ] && start=0
    # The reference client has no centre agents that run, so the kernel starts once the
    # start-up time is over rather than when every entity is taken; its agents build their
    # world's index before they acknowledge, which takes minutes for a whole team.
    [ "$who" = reference ] && start=150
    "$rescue" kernel --preset "$preset" --seed "$seed" --steps 300 --port 0 --json \
        --think-ms 1000 --step-when-ready --start-after "$start" --acknowledge-within 300 > "$out.json" 2> "$out.err" &
    local kernel=$!
    until grep -q "listening on" "$out.err"; do sleep 0.1; done
    local port
    port=$(sed -n 's/^kernel: listening on .*:\([0-9]*\)$/\1/p' "$out.err" | head -1)
    case $who in
        none) ;;
        reference)
            (cd "$work/client" && exec "$python" launcher.py -h 127.0.0.1 -p "$port" \
                -fb "$(count "$preset" fire_brigades)" -pf "$(count "$preset" police_forces)" \
                -at "$(count "$preset" ambulance_teams)" -fs 0 -po 0 -ac 0) > "$out.client" 2>&1 &
            client=$!
            ;;
        untrained | trained)
            local rules=$work/rules/untrained.fs
            [ "$who" = trained ] && rules=$work/rules/3-after-montreal.fs
            "$rescue" team --port "$port" --kb "$rules" > "$out.team" 2>&1
            ;;
    esac
    wait "$kernel"
    if [ -n "$client" ]; then
        # The launcher runs until it is stopped; its agents end with their connections.
        pkill -P "$client" 2> /dev/null || true
        kill "$client" 2> /dev/null || true
    fi
    tail -1 "$out.json" | "$python" -c \
        "import json,sys; s=json.load(sys.stdin); print(f\"{s['score']:.2f} | {s['civilians_alive']} | {s['civilians_saved']}\")"
}

echo "| map | agents | score | civilians alive | saved |"
echo "|---|---|---|---|---|"
for preset in kobe montreal; do
    for who in none reference untrained trained; do
        case $who in
            none) name="none" ;;
            reference) name="rcrs-core-python's agents" ;;
            untrained) name="rescue team, untrained rules" ;;
            trained) name="rescue team, trained rules" ;;
        esac
        echo "| $preset | $name | $(run "$preset" "$who") |"
    done
done
