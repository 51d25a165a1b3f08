#!/usr/bin/env bash
# Drives the real workbench with synthetic X input (xdotool), as a user would: choose the plane tool,
# click the bone to put the plane there, cut, take a screenshot, save the plan; then kill it in the
# middle of the session and start it again, restoring the autosaved plan.
# usage (inside xvfb-run): workbench_drive.sh SKULLCUT DIR      writes DIR/*.json, DIR/screenshot-*.png
set -euo pipefail
exe=$1
dir=$2
W=1200
H=800

source "$(dirname "$0")/drive_support.sh"

start() {  # start EXTRA-ARGS...: the workbench on the phantom, in the background
  "$exe" workbench phantom --size ${W}x${H} --autosave "$dir/autosave.json" --status "$dir/status.json" \
    --screenshots "$dir" "$@" >>"$dir/workbench.log" 2>&1 &
  pid=$!
  wid=$(xdotool search --sync --name "skullcut workbench" | head -1)
  xdotool windowfocus --sync "$wid" 2>/dev/null || true
}

# 1. Load, choose the plane tool, put the plane on the bone under the centre of the view, cut.
start --fresh
wait_for 120 "[ -f '$dir/status.json' ] && grep -q '\"steps\": 1' '$dir/status.json'"
sleep 1
xdotool key p
xdotool mousemove $((W / 2)) $((H / 2))
sleep 0.3
xdotool click 1
sleep 0.5
xdotool key Return
wait_for 120 "grep -q '\"steps\": 2' '$dir/status.json'"
xdotool key g  # the grab tool: the transparent plane no longer tints what lies behind it
sleep 1
xdotool key F12
wait_for 30 "[ -f '$dir/screenshot-1.png' ]"
cp "$dir/status.json" "$dir/status-after-cut.json"

# 2. Grab the upper piece and press it down into the lower one: the collision force, torque and contact
#    points show while it moves (screenshot 2, button still held); the release is one move step.
# The collision models are built in the background; the status file says when they are there.
wait_for 120 "grep -q '\"collision_models_ready\": true' '$dir/status.json'"
xdotool mousemove $((W / 2)) 260 mousedown 1
for i in $(seq 1 12); do
  xdotool mousemove_relative -- 0 4
  sleep 0.1
done
sleep 1
xdotool key F12
wait_for 30 "[ -f '$dir/screenshot-2.png' ]"
xdotool mouseup 1
wait_for 60 "grep -q '\"steps\": 3' '$dir/status.json'"

# 2. Kill it in the middle of the session (no clean exit), start again: the autosave restores the plan.
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
rm -f "$dir/status.json"
start
sleep 2
xdotool key Return  # "Restore the last session?" -> Restore
wait_for 120 "[ -f '$dir/status.json' ] && grep -q '\"steps\": 3' '$dir/status.json'"
cp "$dir/status.json" "$dir/status-restored.json"
xdotool key ctrl+q
wait "$pid"
