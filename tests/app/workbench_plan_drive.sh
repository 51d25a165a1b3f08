#!/usr/bin/env bash
# Drives the real workbench's Plan panel with synthetic X input (xdotool): L, two clicks on the bone
# (two landmarks, N then S), M (their distance as a measurement), F12 (a screenshot of the panel), then
# 5 typed into the selected fragment's anterior mm and Apply move (the panel's fields are where this
# content puts them: two landmarks and one measurement above), F12 again.
# usage (inside xvfb-run): workbench_plan_drive.sh SKULLCUT DIR      writes DIR/autosave.json, DIR/screenshot-*.png
set -euo pipefail
exe=$1
dir=$2
W=1200
H=800

source "$(dirname "$0")/drive_support.sh"

"$exe" workbench phantom --size ${W}x${H} --autosave "$dir/autosave.json" --status "$dir/status.json" \
  --screenshots "$dir" --fresh >>"$dir/workbench.log" 2>&1 &
pid=$!
wid=$(xdotool search --sync --name "skullcut workbench" | head -1)
xdotool windowfocus --sync "$wid" 2>/dev/null || true
wait_for 120 "[ -f '$dir/status.json' ] && grep -q '\"steps\": 1' '$dir/status.json'"
sleep 1
xdotool key l
sleep 3  # the first frames are slow (collision models build in the background); a click would go first
for at in "$((W / 2)) $((H / 2))" "$((W / 2 + 60)) $((H / 2 - 60))"; do
  xdotool mousemove $at
  sleep 0.3
  xdotool click 1
  sleep 2
done
wait_for 60 "grep -q '\"steps\": 3' '$dir/status.json'"
xdotool key m
wait_for 60 "grep -q '\"steps\": 4' '$dir/status.json'"
sleep 1
xdotool key F12
wait_for 30 "[ -f '$dir/screenshot-1.png' ]"
xdotool mousemove 47 677 click 1
sleep 1
xdotool key ctrl+a
xdotool type 5
xdotool key Tab
sleep 1
xdotool mousemove 55 746 click 1
wait_for 60 "grep -q '\"steps\": 5' '$dir/status.json'"
sleep 1
xdotool key F12
wait_for 30 "[ -f '$dir/screenshot-2.png' ]"
xdotool key ctrl+q
wait "$pid"
