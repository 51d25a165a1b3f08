# Sourced by the workbench drive scripts (xdotool under Xvfb).

wait_for() {  # wait_for SECONDS CONDITION: polls CONDITION (a shell expression) every 0.2 s
  local deadline=$((SECONDS + $1))
  until eval "$2"; do
    if [ $SECONDS -ge $deadline ]; then echo "$(basename "$0"): timed out waiting for: $2" >&2; return 1; fi
    sleep 0.2
  done
}
