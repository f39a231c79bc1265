#!/bin/sh
# Drives the real annotator window with xdotool (run under xvfb-run by xvfb_test.cmake): marks the floor, types
# its size, drags a corner, marks a ball and two key-points of a player on frame 2, saves and quits.
# Usage: xvfb_drive.sh ANNOTATE XDOTOOL WORK_DIR
set -u
annotate=$1 xdotool=$2 dir=$3
cd "$dir" || exit 1
"$annotate" clip.mp4 -o out.json --autosave-seconds 0 2>annotate.log &
pid=$!
wid=$(timeout 60 "$xdotool" search --sync --onlyvisible --name '^sportpose_annotate$' | head -1)
if [ -z "$wid" ]; then
  echo "the annotator window did not appear"; cat annotate.log; kill $pid 2>/dev/null; exit 1
fi
sleep 1
# highgui reads one key per loop turn: keys are sent slowly enough for each to be seen.
key() { "$xdotool" key "$1"; sleep 0.3; }
click() { "$xdotool" mousemove --window "$wid" "$1" "$2" click 1; sleep 0.3; }
"$xdotool" mousemove --window "$wid" 320 200; sleep 0.3
key f
click 100 300; click 540 300; click 450 150; click 190 150
for k in 2 0 space 1 0 Return; do key $k; done
# drag c3 by (+10, -10)
"$xdotool" mousemove --window "$wid" 450 150 mousedown 1; sleep 0.3
"$xdotool" mousemove --window "$wid" 455 145; sleep 0.3
"$xdotool" mousemove --window "$wid" 460 140; sleep 0.3
"$xdotool" mouseup 1; sleep 0.3
# "." rather than Right: a Qt highgui gives the arrow keys to its widgets, not to waitKey
key period; key period
key b; click 320 250; key s
key p; click 300 200; click 300 120; key Escape
key w
for i in $(seq 1 120); do [ -f out.json ] && break; sleep 0.5; done
key q
for i in $(seq 1 60); do kill -0 $pid 2>/dev/null || break; sleep 0.5; done
if kill -0 $pid 2>/dev/null; then
  echo "the annotator did not quit on q"; kill $pid; cat annotate.log; exit 1
fi
wait $pid
status=$?
cat annotate.log
exit $status
