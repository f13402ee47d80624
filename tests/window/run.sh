#!/usr/bin/env bash
# A real window: `skater view` on the bundled session under Xvfb, a screenshot of the root
# window, and a check that it is not blank (many colours, the app's panels and 3D view).
# Usage: tests/window/run.sh path/to/skater [screenshot.png [recording.mcap]]
set -euo pipefail
skater="$(realpath "$1")"
shot="${2:-${TMPDIR:-/tmp}/skater-window.png}"
recording="${3:+$(realpath "$3")}"
cd "$(dirname "$0")/../.."
for tool in Xvfb import convert; do
    command -v "$tool" >/dev/null || { echo "window test needs $tool (apt-get install xvfb xauth imagemagick)" >&2; exit 1; }
done

display=""
for n in $(seq 90 120); do
    if [ ! -e "/tmp/.X11-unix/X$n" ] && [ ! -e "/tmp/.X$n-lock" ]; then display=":$n"; break; fi
done
[ -n "$display" ] || { echo "no free X display number" >&2; exit 1; }
Xvfb "$display" -screen 0 1600x1000x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
app=""
cleanup() { [ -n "$app" ] && kill "$app" 2>/dev/null; kill "$xvfb" 2>/dev/null || true; }
trap cleanup EXIT
sleep 1

log="$(mktemp)"
DISPLAY="$display" "$skater" view ${recording:+"$recording"} >"$log" 2>&1 &
app=$!
# Wait for the window to draw (software GL is slow on its first frames), then look.
for _ in $(seq 1 60); do
    sleep 1
    kill -0 "$app" 2>/dev/null || { echo "skater view exited early:" >&2; cat "$log" >&2; exit 1; }
    DISPLAY="$display" import -window root "$shot" 2>/dev/null || continue
    colours=$(convert "$shot" -format '%k' info:)
    [ "$colours" -gt 2000 ] && break
done
colours=$(convert "$shot" -format '%k' info:)
# The upper body is drawn orange: some pixels must be close to it.
orange=$(convert "$shot" -alpha off -fuzz 15% -fill black +opaque 'srgb(240,115,13)' \
    -fill white -opaque 'srgb(240,115,13)' -format '%[fx:int(mean*w*h)]' info:)
echo "window screenshot $shot: $colours colours, $orange body-coloured pixels"
[ "$colours" -gt 2000 ] || { echo "the window looks blank" >&2; cat "$log" >&2; exit 1; }
[ "$orange" -gt 500 ] || { echo "no skater in the 3D view" >&2; exit 1; }
