#!/bin/sh
# The plots of doc/accuracy.md ("Motion capture") from the JSON lines of scripts/eval_mocap_grid.sh:
#
#   scripts/plot_accuracy.sh CLIPS.jsonl SWEEPS.jsonl OUTDIR
#
# CLIPS.jsonl holds the runs "goal" and "auto" of every clip (one window length); SWEEPS.jsonl the runs "goal",
# "noiseS", "heightP" and "stepN" (another window length is fine), and optionally "auto" and "autonoiseS" (automatic
# mode's noise sweep, drawn dashed beside the hints'). Writes OUTDIR/accuracy_per_clip.png (rr- and
# PA-MPJPE per clip, both modes), OUTDIR/accuracy_per_joint.png (key-frame rr error per joint) and
# OUTDIR/accuracy_sweeps.png (the means against noise, player height and key-frame step). Needs jq and gnuplot
# (Debian: jq, gnuplot-nox); failed runs are left out.
set -eu
if [ $# -ne 3 ]; then
    echo "usage: scripts/plot_accuracy.sh CLIPS.jsonl SWEEPS.jsonl OUTDIR" >&2
    exit 2
fi
clips=$1 sweeps=$2 out=$3
for f in "$clips" "$sweeps"; do
    [ -f "$f" ] || { echo "error: $f: no such file" >&2; exit 2; }
done
command -v jq >/dev/null && command -v gnuplot >/dev/null ||
    { echo "error: plot_accuracy.sh needs jq and gnuplot (apt-get install jq gnuplot-nox)" >&2; exit 2; }
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Per clip: name, goal rr, goal PA, auto rr, auto PA (clips in the file's order of first appearance, sorted).
jq -s -r '[.[] | select(.result.error | not)] | group_by(.clip)[] |
          (map(select(.run == "goal"))[0].result // {}) as $g | (map(select(.run == "auto"))[0].result // {}) as $a |
          "\(.[0].clip | sub("_normal_00"; "_")) \($g.rr_mpjpe_mm // "NaN") \($g.pa_mpjpe_mm // "NaN") \($a.rr_mpjpe_mm // "NaN") \($a.pa_mpjpe_mm // "NaN")"' \
    "$clips" > "$tmp/clips.dat"
# Per joint, key-frames: joint, goal mean, auto mean.
jq -s -r '[.[] | select(.result.error | not)] as $all |
          ["head","l_hip","r_hip","l_knee","r_knee","l_ankle","r_ankle","l_shoulder","r_shoulder","l_elbow","r_elbow","l_wrist","r_wrist"][] as $j |
          def m(run): ([$all[] | select(.run == run) | .result.keyframe_per_joint_rr_mm[$j]] | if length > 0 then add / length else "NaN" end);
          "\($j) \(m("goal")) \(m("auto"))"' "$clips" > "$tmp/joints.dat"
# Sweeps: one file per swept quantity, "x mean_rr mean_pa"; the run of the goal setting (hints: "goal", automatic
# mode: "auto") is the point at 2 px, 250 px, step 5.
sweep() {  # $1 run-name prefix, $2 goal-setting value, $3 output, $4 the goal setting's run (default goal)
    jq -s -r --arg p "$1" --arg g "$2" --arg base "${4:-goal}" '[.[] | select(.result.error | not)] | group_by(.run)[] |
        (.[0].run) as $r | select(($r | startswith($p)) or $r == $base) |
        "\(if $r == $base then $g else ($r | ltrimstr($p)) end) \(map(.result.rr_mpjpe_mm) | add / length) \(map(.result.pa_mpjpe_mm) | add / length)"' \
        "$sweeps" | sort -n > "$3"
}
sweep noise 2 "$tmp/noise.dat"
sweep height 250 "$tmp/height.dat"
sweep step 5 "$tmp/step.dat"
# Automatic mode's noise sweep ("autonoiseS" and "auto"), drawn beside the hints' where SWEEPS has it.
sweep autonoise 2 "$tmp/autonoise.dat" auto
autonoise_plot=""
[ "$(grep -c . "$tmp/autonoise.dat")" -gt 1 ] &&
    autonoise_plot=", \"$tmp/autonoise.dat\" using 1:2 title \"rr-MPJPE, automatic\" lw 2 pt 7 dt 2, \"\" using 1:3 title \"PA-MPJPE, automatic\" lw 2 pt 5 dt 2"

gnuplot <<EOF
set terminal pngcairo size 1400,520 font "DejaVu Sans,11" noenhanced
set yrange [0:*]
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set grid ytics
set ylabel "mm"
set xtics rotate by -40 scale 0 font ",9"
set key top left
set title "Motion capture, per clip: hints (goal setting) and automatic mode"
set output "$out/accuracy_per_clip.png"
plot "$tmp/clips.dat" using 2:xtic(1) title "rr-MPJPE, hints" lc rgb "#1f77b4", \
     "" using 3 title "PA-MPJPE, hints" lc rgb "#9ecae1", \
     "" using 4 title "rr-MPJPE, automatic" lc rgb "#d62728", \
     "" using 5 title "PA-MPJPE, automatic" lc rgb "#fcae91"
set title "Root-relative error per joint, key-frames (mean over the clips)"
set xtics rotate by 0 font ",10"
set output "$out/accuracy_per_joint.png"
plot "$tmp/joints.dat" using 2:xtic(1) title "hints" lc rgb "#1f77b4", \
     "" using 3 title "automatic" lc rgb "#d62728"
set terminal pngcairo size 1400,420 font "DejaVu Sans,11" noenhanced
set output "$out/accuracy_sweeps.png"
unset style
set style data linespoints
set multiplot layout 1,3 title "Sweeps (hints, and automatic mode where dashed; mean over the clips; one setting changed at a time)"
set key bottom right
set title "key-point noise"
set xlabel "sigma, px"
plot "$tmp/noise.dat" using 1:2 title "rr-MPJPE" lw 2 pt 7, "" using 1:3 title "PA-MPJPE" lw 2 pt 5$autonoise_plot
set title "player height"
set xlabel "px"
plot "$tmp/height.dat" using 1:2 title "rr-MPJPE" lw 2 pt 7, "" using 1:3 title "PA-MPJPE" lw 2 pt 5
set title "key-frame step"
set xlabel "frames (25 fps)"
plot "$tmp/step.dat" using 1:2 title "rr-MPJPE" lw 2 pt 7, "" using 1:3 title "PA-MPJPE" lw 2 pt 5
unset multiplot
EOF
echo "wrote $out/accuracy_per_clip.png $out/accuracy_per_joint.png $out/accuracy_sweeps.png"
