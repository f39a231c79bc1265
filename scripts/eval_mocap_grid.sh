#!/bin/sh
# The motion-capture evaluation grid (doc/accuracy.md, "Motion capture"):
# `sportpose eval-mocap` on every CMU and Bandai clip of DATA (../shared/data/mocap), one JSON line per run.
#
#   scripts/eval_mocap_grid.sh DATA [OUT.jsonl] [PART...]
#
# PART selects what runs (default: goal auto):
#   goal    hints, sigma 2 px, key-frame step 5, player 250 px (the goal setting), every clip
#   auto    the same without hints or contacts (automatic mode), every clip
#   height  goal setting at 150 and 400 px (the 250 px run is `goal`), every clip
#   noise   goal setting at noise 0, 1, 4 px, every clip
#   step    goal setting at key-frame steps 1 and 10, every clip
#   autonoise  automatic mode at noise 0, 1, 4 px, every clip
# Each run takes a window of at most WINDOW frames (default 51, about 2 s at 25 fps) from the middle of the clip,
# since the solver takes a few seconds per key-frame. Environment: SPORTPOSE (the tool, default build/bin/sportpose),
# WINDOW, SEED (default 1), EXTRA (more eval-mocap options), CLIPS (clip names without .bvh, space-separated:
# only those). A run that fails is recorded with its exit code.
# PRIOR=heldout gives the solver a pose prior (`--pose-prior`) for each clip trained on the clips of DATA of every
# other subject (`sportpose train-pose-prior`; subjects: CMU 13, CMU 131, CMU martial arts, CMU golf, Bandai
# dataset 1, Bandai dataset 2), written to OUT.jsonl.priors/: the clip's own subject never trains its prior.
#
#   scripts/eval_mocap_grid.sh --table OUT.jsonl   prints the Markdown tables of doc/accuracy.md (needs jq)
set -u
if [ "${1:-}" = "--table" ]; then
    [ -f "${2:-}" ] || { echo "error: --table: ${2:-}: no such file" >&2; exit 2; }
    f=$2
    echo "| clip | run | frames | key-frames | rr-MPJPE mm | key-frame rr mm | in-between rr mm | PA-MPJPE mm | MPJPE mm | pelvis mm (depth) | bones % | focal % | trunk median deg | trunk > 30 deg | s |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    jq -r 'def r: if type == "number" then (. * 10 | round / 10 | tostring) else "-" end;
           if .result.error then "| \(.clip) | \(.run) | failed: exit \(.result.exit_code) \(.result.error) |||||||||||||"
           else .result as $r | "| \(.clip) | \(.run) | \($r.frames) | \($r.keyframes) | \($r.rr_mpjpe_mm|r) | \($r.keyframe_rr_mpjpe_mm|r) | \($r.inbetween_rr_mpjpe_mm|r) | \($r.pa_mpjpe_mm|r) | \($r.mpjpe_mm|r) | \($r.root_error_mm|r) (\($r.root_depth_error_mm|r)) | \($r.bone_length_error_pct|r) | \($r.focal_error_pct|r) | \($r.trunk_rotation_error_deg_median|r) | \($r.trunk_flip_keyframes)/\($r.keyframes) | \($r.seconds|r) |" end' "$f"
    echo
    echo "Means over the runs of each kind (failed runs left out; their count in the last column):"
    echo
    echo "| run | clips | rr-MPJPE mm | key-frame rr mm | in-between rr mm | PA-MPJPE mm | pelvis mm | bones % | focal % | rr along sight mm | rr across mm | failed |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    jq -s -r 'def r: if type == "number" then (. * 10 | round / 10 | tostring) else "-" end;
              def m(f): (map(f) | add / length);
              group_by(.run)[] | . as $g | (map(select(.result.error | not)) | map(.result)) as $ok |
              if ($ok|length) == 0 then "| \($g[0].run) | 0 |||||||||| \($g|length) |" else
              "| \($g[0].run) | \($ok|length) | \($ok|m(.rr_mpjpe_mm)|r) | \($ok|m(.keyframe_rr_mpjpe_mm)|r) | \($ok|m(.inbetween_rr_mpjpe_mm // .rr_mpjpe_mm)|r) | \($ok|m(.pa_mpjpe_mm)|r) | \($ok|m(.root_error_mm)|r) | \($ok|m(.bone_length_error_pct)|r) | \($ok|m(.focal_error_pct)|r) | \($ok|m(.rr_depth_mm)|r) | \($ok|m(.rr_lateral_mm)|r) | \(($g|length) - ($ok|length)) |" end' "$f"
    echo
    echo "Root-relative error per joint, mm (mean over the clips of each run; key-frames / all frames):"
    echo
    echo "| run | head | l_hip | r_hip | l_knee | r_knee | l_ankle | r_ankle | l_shoulder | r_shoulder | l_elbow | r_elbow | l_wrist | r_wrist |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    jq -s -r 'def r: if type == "number" then (. | round | tostring) else "-" end;
              def m(f): (map(f) | add / length);
              group_by(.run)[] | (map(select(.result.error | not)) | map(.result)) as $ok | select(($ok|length) > 0) |
              "| \(.[0].run) | " + ([ "head","l_hip","r_hip","l_knee","r_knee","l_ankle","r_ankle","l_shoulder","r_shoulder","l_elbow","r_elbow","l_wrist","r_wrist" ] as $names |
              [$names[] as $n | "\($ok|m(.keyframe_per_joint_rr_mm[$n])|r) / \($ok|m(.per_joint_rr_mm[$n])|r)"] | join(" | ")) + " |"' "$f"
    exit 0
fi
if [ $# -lt 1 ] || [ ! -d "$1" ]; then
    echo "usage: $0 DATA_DIR [OUT.jsonl] [goal|auto|height|noise|step|autonoise ...] | $0 --table OUT.jsonl" >&2
    exit 2
fi
data=$1
out=${2:-eval_mocap_grid.jsonl}
[ $# -ge 2 ] && shift 2 || shift 1
parts=${*:-goal auto}
tool=${SPORTPOSE:-build/bin/sportpose}
window=${WINDOW:-51}
seed=${SEED:-1}
extra=${EXTRA:-}
[ -x "$tool" ] || { echo "error: $tool: not built (cmake --build build --target sportpose)" >&2; exit 2; }

# Frames of a clip at 25 fps, from its header (Frames x Frame Time), as eval-mocap resamples it.
frames25() {
    awk '/^Frames:/ {n = $2} /^Frame Time:/ {t = $3; printf "%d\n", (n - 1) * t * 25 + 1e-6 + 1; exit}' "$1"
}

run() {  # run CLIP LABEL OPTIONS...
    clip=$1; label=$2; shift 2
    n=$(frames25 "$clip")
    if [ "$n" -gt "$window" ]; then first=$(( (n - window) / 2 )); last=$(( first + window - 1 ));
    else first=0; last=$(( n - 1 )); fi
    # shellcheck disable=SC2086
    prior_option=""
    [ "${PRIOR:-}" = heldout ] && prior_option="--pose-prior $out.priors/$(subject "$clip").yml.gz"
    result=$("$tool" eval-mocap "$clip" --frames "$first" "$last" --seed "$seed" "$@" $prior_option $extra --json \
             2>/tmp/eval_mocap_grid.err.$$)
    code=$?
    if [ $code -ne 0 ] || [ -z "$result" ]; then
        msg=$(tr '"\\' "''" < /tmp/eval_mocap_grid.err.$$ | grep '^error' | head -n 1)
        result="{\"error\": \"$msg\", \"exit_code\": $code}"
    fi
    printf '{"clip": "%s", "run": "%s", "options": "%s", "frames_window": [%d, %d], "result": %s}\n' \
        "$(basename "$clip" .bvh)" "$label" "$*" "$first" "$last" "$result" >> "$out"
    echo "$(basename "$clip" .bvh) $label $* -> exit $code" >&2
}

subject() {  # the capture subject of a clip, by its name
    case $(basename "$1" .bvh) in
        13_*) echo cmu13 ;; 131_*) echo cmu131 ;; martial_*) echo martial ;; cmuGolf) echo golf ;;
        dataset-1_*) echo bandai1 ;; dataset-2_*) echo bandai2 ;; *) basename "$1" .bvh ;;
    esac
}

# scaled_131_01 is 131_01 in metres: the same motion, left out.
clips=$(ls "$data"/cmu/*.bvh "$data"/bandai/*.bvh 2>/dev/null | grep -v scaled_)
if [ "${PRIOR:-}" = heldout ]; then
    mkdir -p "$out.priors" || exit 2
    for c in $clips; do
        name=$(subject "$c")
        [ -f "$out.priors/$name.yml.gz" ] && continue
        others=""
        for o in $clips; do [ "$(subject "$o")" != "$name" ] && others="$others $o"; done
        # shellcheck disable=SC2086
        "$tool" train-pose-prior --every 0.04 -o "$out.priors/$name.yml.gz" $others >&2 || exit 2
    done
elif [ -n "${PRIOR:-}" ]; then
    echo "error: PRIOR: only 'heldout' is known" >&2; exit 2
fi
if [ -n "${CLIPS:-}" ]; then
    keep=""
    for c in $clips; do
        for name in $CLIPS; do [ "$(basename "$c" .bvh)" = "$name" ] && keep="$keep $c"; done
    done
    clips=$keep
fi
[ -n "$clips" ] || { echo "error: $data: no cmu/*.bvh nor bandai/*.bvh" >&2; exit 2; }
goal="--hints --noise 2 --keyframe-step 5 --player-height-px 250"
for part in $parts; do
    for clip in $clips; do
        case $part in
            goal) run "$clip" goal $goal ;;
            auto) run "$clip" auto --noise 2 --keyframe-step 5 --player-height-px 250 ;;
            height) for p in 150 400; do run "$clip" "height$p" --hints --noise 2 --keyframe-step 5 --player-height-px $p; done ;;
            noise) for s in 0 1 4; do run "$clip" "noise$s" --hints --noise $s --keyframe-step 5 --player-height-px 250; done ;;
            step) for k in 1 10; do run "$clip" "step$k" --hints --noise 2 --keyframe-step $k --player-height-px 250; done ;;
            autonoise) for s in 0 1 4; do run "$clip" "autonoise$s" --noise $s --keyframe-step 5 --player-height-px 250; done ;;
            *) echo "error: unknown part '$part'" >&2; exit 2 ;;
        esac
    done
done
rm -f /tmp/eval_mocap_grid.err.$$
