#!/usr/bin/env bash
# Checks that a change left every number the program computes as it was: the reference
# `dynamics` summary and the reference `run`'s epoch records of the working tree against those
# (and its last checkpoint: worn meshes, end state) of a base commit, compared bit for bit after
# parsing (JSON key order, wall times and the recording id aside).
# A refactor must pass it; a change of physics is expected to fail it.
#
#   tools/same-numbers.sh [--quick] [BASE]      (BASE: a commit, default HEAD)
#
# --quick shortens the run to 3 epochs (a minute or two); without it the whole reference run
# goes to the cage's life (about 5 minutes a binary on a 2-core machine).
#
# The base is built from a git worktree into a target directory of its own
# (target/same-numbers/base-target, seeded once with a copy of this checkout's compiled
# dependencies): two source trees building into one target directory let cargo take one's
# artifacts for the other's, and the comparison would be of a binary with itself. The script
# refuses two identical binaries from differing sources. The binaries are kept under
# target/same-numbers/.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

quick=0
if [ "${1:-}" = "--quick" ]; then
    quick=1
    shift
fi
base=$(git rev-parse --verify "${1:-HEAD}^{commit}")
work="$root/target/same-numbers"
mkdir -p "$work"
target_dir=$(cargo metadata --format-version 1 --no-deps | python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')

build() { # build DIR TARGET NAME: the release binary of the tree in DIR, copied to $work/NAME
    (cd "$1" && CARGO_TARGET_DIR="$2" cargo build --release --quiet --bin cagewear)
    cp "$2/release/cagewear" "$work/$3"
}

base_target="$work/base-target"
if [ ! -d "$base_target/release" ]; then
    echo "same-numbers: seeding $base_target with the compiled dependencies"
    mkdir -p "$base_target"
    cp -a "$target_dir/release" "$base_target/"
fi
# Never this crate's own artifacts from the other tree.
rm -rf "$base_target"/release/.fingerprint/cagewear-* "$base_target"/release/deps/*cagewear* \
    "$base_target"/release/cagewear "$base_target"/release/libcagewear*

tree="$work/base-tree"
git worktree remove --force "$tree" >/dev/null 2>&1 || rm -rf "$tree"
git worktree prune
git worktree add --detach --quiet "$tree" "$base"
trap 'git worktree remove --force "$tree" >/dev/null 2>&1 || true' EXIT
echo "same-numbers: building the base $(git rev-parse --short "$base")"
build "$tree" "$base_target" base-cagewear
echo "same-numbers: building the working tree"
build "$root" "$target_dir" new-cagewear
if cmp -s "$work/base-cagewear" "$work/new-cagewear" \
    && ! git diff --quiet "$base" -- src Cargo.toml Cargo.lock; then
    echo "same-numbers: the two binaries are one file although the sources differ: a build was reused"
    exit 1
fi

run_args=()
if [ "$quick" = 1 ]; then
    run_args=(--set cosim.max_epochs=3)
fi
# Each binary runs its own tree's reference scenario.
for which in base new; do
    bin="$work/$which-cagewear"
    scenario="$root/scenarios/reference.toml"
    [ "$which" = base ] && scenario="$tree/scenarios/reference.toml"
    rm -rf "$work/$which-out"
    mkdir -p "$work/$which-out"
    echo "same-numbers: $which: dynamics and run on its scenarios/reference.toml"
    "$bin" dynamics "$scenario" --out "$work/$which-out/dynamics" --quiet \
        --set output.mcap=false --set output.rerun=false --set output.plots=false >/dev/null
    "$bin" run "$scenario" --out "$work/$which-out/run" --quiet "${run_args[@]}" \
        --set output.mcap=false --set output.rerun=false --set output.plots=false >/dev/null
done

python3 - "$work/base-out" "$work/new-out" <<'EOF'
import json, sys

base, new = sys.argv[1], sys.argv[2]

def strip(value):
    """The value without wall times (they differ from run to run)."""
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items()
                if not k.startswith("wall_time") and k != "recording_id"}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value

def differences(a, b, path=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                yield f"{path}.{k}: only in the {'new' if k in b else 'base'} output"
            else:
                yield from differences(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            yield f"{path}: {len(a)} items in the base, {len(b)} in the new"
        for i, (x, y) in enumerate(zip(a, b)):
            yield from differences(x, y, f"{path}[{i}]")
    elif a != b or type(a) is not type(b):
        yield f"{path}: base {a!r}, new {b!r}"

failed = False
for name in ["dynamics/summary.json", "run/summary.json", "run/checkpoint.json"]:
    a = strip(json.load(open(f"{base}/{name}")))
    b = strip(json.load(open(f"{new}/{name}")))
    found = list(differences(a, b))
    if found:
        failed = True
        print(f"same-numbers: {name}: {len(found)} difference(s)")
        for line in found[:20]:
            print("  " + line)
    else:
        print(f"same-numbers: {name}: identical")
sys.exit(1 if failed else 0)
EOF
