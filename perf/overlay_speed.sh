#!/bin/sh
# This file is part of sportpose. The speed of sportpose_overlay against a plain ffmpeg transcode (doc/overlay.md,
# doc/performance.md "Overlay"): at 1080p, wall time of
#     ffmpeg -i OUT.mp4 -c:v libx264 -preset veryfast -crf 20 -c:a copy X.mp4
# (re-encoding the same overlaid frames) divided by the wall time of the sportpose_overlay run that made OUT.mp4.
# The target is a ratio >= 0.90: the codec dominates, the drawing does not.
#
#   perf/overlay_speed.sh [BUILD_DIR [SECONDS [RUNS]]]      (defaults: build 20 3)
#
# Makes a 1080p clip (lavfi testsrc2 + a sine tone, H.264 veryfast crf 20 + AAC) and a matching reconstruction
# (sportpose_overlay_fixture: a 10 m x 6 m floor with its grid, 6 players, a ball), then runs both commands RUNS
# times, alternately, and prints each time and the ratio of the medians (also of user+sys CPU time).
set -eu
build=${1:-build}
seconds=${2:-20}
runs=${3:-3}
bin=$(cd "$build/bin" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/overlay_speed.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"

echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'); $(ffmpeg -version | head -1)"
echo "making a ${seconds} s 1920x1080 25 fps clip with audio ..."
ffmpeg -v error -y -f lavfi -i testsrc2=s=1920x1080:r=25:d="$seconds" -f lavfi -i sine=frequency=440:duration="$seconds" \
    -c:v libx264 -preset veryfast -crf 20 -pix_fmt yuv420p -c:a aac -shortest in.mp4
frames=$((seconds * 25))
"$bin/sportpose_overlay_fixture" --size 1920 1080 --frames 0 $((frames - 1)) --players 6 -r recon.json -s scene.json

# Wall and CPU (user + sys) seconds of one command, as "wall cpu" (CPU "-" without GNU time).
timed() {
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -f "%e %U %S" -o times.txt "$@"
        awk '{printf "%.3f %.3f\n", $1, $2 + $3}' times.txt
    else
        t0=$(date +%s.%N)
        "$@"
        echo "$t0 $(date +%s.%N)" | awk '{printf "%.3f -\n", $2 - $1}'
    fi
}

ours=""; theirs=""
i=1
while [ $i -le "$runs" ]; do
    o=$(timed "$bin/sportpose_overlay" -i in.mp4 -r recon.json -s scene.json -o out.mp4 --quiet)
    f=$(timed ffmpeg -v error -y -i out.mp4 -c:v libx264 -preset veryfast -crf 20 -c:a copy x.mp4)
    echo "run $i: sportpose_overlay $o (wall s, cpu s)   ffmpeg $f"
    ours="$ours$o\n"; theirs="$theirs$f\n"
    i=$((i + 1))
done
median() { printf "$1" | awk 'NF' | sort -n -k"$2" | awk -v k="$2" '{v[NR] = $k} END {print v[int((NR + 1) / 2)]}'; }
ow=$(median "$ours" 1); fw=$(median "$theirs" 1); oc=$(median "$ours" 2); fc=$(median "$theirs" 2)
echo "frames: $frames (in.mp4), $(ffprobe -v error -count_frames -select_streams v -show_entries stream=nb_read_frames -of csv=p=0 out.mp4) (out.mp4)"
echo "median wall: sportpose_overlay $ow s ($(echo "$frames $ow" | awk '{printf "%.1f", $1 / $2}') fps), ffmpeg $fw s"
echo "median cpu:  sportpose_overlay $oc s, ffmpeg $fc s"
echo "ratio (ffmpeg wall / sportpose_overlay wall): $(echo "$fw $ow" | awk '{printf "%.3f", $1 / $2}')  (target >= 0.90)"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ratio of cpu time: $(echo "$fc $oc" | awk '{printf "%.3f", $1 / $2}')"
