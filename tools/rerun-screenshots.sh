#!/usr/bin/env bash
# Screenshots of a run's Rerun recording in the real viewer, as a user opens it: the default
# layout on `sim_time` (as it opens) and on `wear_time` (switched in the time panel's timeline
# menu, with two clicks, as a user would), then checks that every view shows data, that no view
# carries an error badge and that the viewer logged no error.
#
#   tools/rerun-screenshots.sh RUN_DIR
#
# Writes RUN_DIR/screenshots/sim_time.png and wear_time.png (1600x1000) and
# RUN_DIR/screenshots/viewer.log. Needs no GPU: the viewer (rerun-sdk's, from the cached
# environment of tools/verify-outputs.sh) draws with Mesa's software Vulkan (lavapipe) into an
# Xvfb display; `import` (ImageMagick) grabs the screen and `xdotool` moves the mouse and
# clicks. Whatever of these is missing is installed with apt-get. Takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

RUN_DIR="${1:?usage: tools/rerun-screenshots.sh RUN_DIR}"
[ -f "$RUN_DIR/run.rrd" ] || { echo "rerun-screenshots: no $RUN_DIR/run.rrd"; exit 2; }
OUT="$RUN_DIR/screenshots"
mkdir -p "$OUT"

# The window size and where the time panel's timeline menu is in it (the layout collapses
# the time panel to one row at the bottom: its timeline button, then the menu above it lists
# epoch, sim_time, wear_time).
WIDTH=1600
HEIGHT=1000
TIMELINE_BUTTON=(142 985)
WEAR_TIME_ITEM=(152 958)
# Seconds for the viewer to load the file and draw it with the software renderer.
SETTLE="${CAGEWEAR_SCREENSHOT_SETTLE:-20}"

packages=()
command -v Xvfb >/dev/null || packages+=(xvfb)
command -v import >/dev/null || packages+=(imagemagick)
command -v xdotool >/dev/null || packages+=(xdotool)
command -v xwininfo >/dev/null || packages+=(x11-utils)
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd.*.json >/dev/null 2>&1 \
    || packages+=(mesa-vulkan-drivers libvulkan1)
for lib in libxkbcommon-x11-0 libxcursor1 libxrandr2 libxi6 libegl1; do
    dpkg -s "$lib" >/dev/null 2>&1 || packages+=("$lib")
done
if [ ${#packages[@]} -gt 0 ]; then
    echo "rerun-screenshots: installing ${packages[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
fi

source tools/verify-venv.sh
viewer=$(ls "$VENV"/lib/python3*/site-packages/rerun_sdk/rerun_cli/rerun)

work=$(mktemp -d -t cagewear-screenshots-XXXXXX)
xvfb_pid=""
viewer_pid=""
cleanup() {
    [ -n "$viewer_pid" ] && kill "$viewer_pid" 2>/dev/null && wait "$viewer_pid" 2>/dev/null
    [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null && wait "$xvfb_pid" 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT

# A free display number. Without the Composite extension the window stays black: the viewer
# asks for a 32-bit (transparent) visual.
display=90
while [ -e "/tmp/.X11-unix/X$display" ] || [ -e "/tmp/.X$display-lock" ]; do
    display=$((display + 1))
done
Xvfb ":$display" -screen 0 "${WIDTH}x${HEIGHT}x24" -nolisten tcp -extension Composite \
    >"$work/xvfb.log" 2>&1 &
xvfb_pid=$!
export DISPLAY=":$display"
for _ in $(seq 50); do
    xwininfo -root >/dev/null 2>&1 && break
    sleep 0.2
done

# A viewer of its own: fresh state (no remembered layout), its own port, Vulkan (the GL
# renderer cannot draw to R32Float textures here).
mkdir -p "$work/data" "$work/runtime"
chmod 700 "$work/runtime"
files=("$RUN_DIR"/run.part-to-epoch-*.rrd "$RUN_DIR/run.rrd")
[ -e "${files[0]}" ] || files=("$RUN_DIR/run.rrd")
XDG_DATA_HOME="$work/data" XDG_RUNTIME_DIR="$work/runtime" RUST_LOG=warn NO_COLOR=1 \
    "$viewer" --renderer vulkan --window-size "${WIDTH}x${HEIGHT}" --new \
    --hide-welcome-screen "${files[@]}" >"$OUT/viewer.log" 2>&1 &
viewer_pid=$!
for _ in $(seq 100); do
    xwininfo -root -tree 2>/dev/null | grep -q '"Rerun"' && break
    sleep 0.3
done
sleep "$SETTLE"
kill -0 "$viewer_pid" 2>/dev/null || { echo "rerun-screenshots: the viewer exited:"; cat "$OUT/viewer.log"; exit 1; }

shot() { # shot NAME: the whole screen, the mouse parked in the bottom-right corner
    xdotool mousemove $((WIDTH - 1)) $((HEIGHT - 1))
    sleep 2
    import -window root "$OUT/$1.png"
}
shot sim_time
xdotool mousemove "${TIMELINE_BUTTON[@]}" click 1
sleep 2
xdotool mousemove "${WEAR_TIME_ITEM[@]}" click 1
sleep 5
shot wear_time

kill "$viewer_pid"
wait "$viewer_pid" 2>/dev/null || true
viewer_pid=""

status=0
# The viewer's own complaints (warnings about the software renderer and the container are
# expected here; errors and panics are not).
if grep -E 'ERROR|panicked' "$OUT/viewer.log" >/dev/null; then
    echo "rerun-screenshots: the viewer logged errors:"
    grep -E 'ERROR|panicked' "$OUT/viewer.log"
    status=1
fi
"$VENV/bin/python" tools/screenshot_check.py "$OUT/sim_time.png" "$OUT/wear_time.png" || status=1
# The switch took effect: the time panel's timeline button reads differently.
button() { convert "$1" -crop "120x24+$((TIMELINE_BUTTON[0] - 40))+$((TIMELINE_BUTTON[1] - 12))" rgb:- | md5sum; }
if [ "$(button "$OUT/sim_time.png")" = "$(button "$OUT/wear_time.png")" ]; then
    echo "rerun-screenshots: the wear_time screenshot is the sim_time one: the timeline switch failed"
    status=1
fi
[ "$status" = 0 ] && echo "rerun-screenshots: $OUT/sim_time.png, $OUT/wear_time.png"
exit "$status"
