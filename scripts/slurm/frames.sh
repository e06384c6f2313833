#!/usr/bin/env bash
# Submits an animation to Slurm: a job array with one task a frame; task f renders frame f of
# SCENE's [animation] (`illum render SCENE --frames f..f+1`). Frames are independent: there is
# nothing to merge, and a failed frame can be resubmitted alone (--array=f).
#
#   scripts/slurm/frames.sh SCENE A..B PATTERN [RENDER OPTIONS...]
#
# A..B is half-open (frames A to B-1), as --frames is. PATTERN is illum's -o with a run of #
# for the frame number (out/frame-####.png); logs go to PATTERN's folder as frame-F.log (a
# shared filesystem: every node must see SCENE and that folder). RENDER OPTIONS are passed to
# every frame (e.g. --mode global --spp 1024).
# Environment: ILLUM (the binary, default `illum` on PATH), SBATCH_ARGS (extra sbatch
# options, e.g. "--partition=render --cpus-per-task=32").
# Prints the array's job id.
set -euo pipefail

if [[ $# -lt 3 ]]; then
    sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 2
fi
scene=$1 range=$2 pattern=$3
shift 3
illum=${ILLUM:-illum}
if ! [[ $range =~ ^([0-9]+)\.\.([0-9]+)$ ]] || ((BASH_REMATCH[1] >= BASH_REMATCH[2])); then
    echo "frames.sh: A..B must be a non-empty range of frame numbers, not $range" >&2
    exit 2
fi
first=${BASH_REMATCH[1]} end=${BASH_REMATCH[2]}
dir=$(dirname "$pattern")
mkdir -p "$dir"
# shellcheck disable=SC2206
extra=(${SBATCH_ARGS:-})
q() { printf '%q' "$1"; }
qs() { printf ' %q' "$@"; }

cat >"$dir/frame.sh" <<JOB
#!/usr/bin/env bash
set -euo pipefail
f=\$SLURM_ARRAY_TASK_ID
exec $(q "$illum") render $(q "$scene") --frames "\$f..\$((f + 1))" -q -o $(q "$pattern")$(qs "$@")
JOB
array=$(sbatch --parsable --array="$first-$((end - 1))" --job-name=illum-frame \
    --output="$dir/frame-%a.log" "${extra[@]}" "$dir/frame.sh")
echo "${array%%;*}"
