#!/usr/bin/env bash
# `sunshift edit` in a real window under Xvfb, driven by xdotool as a user would: click the
# sun, drag it down towards the horizon, let it rest, press s, quit. Then the saved command is
# run and must reproduce the saved image bit for bit (idiff). A screenshot of the window is
# kept for the README (OUT/editor.png) and the drag-to-screen latencies are summarised.
#
# Usage: editor_xvfb_test.sh SUNSHIFT PHOTO OUT_DIR CACHE_DIR [SUN_X SUN_Y END_X END_Y [KEYS]]
#   SUN_X SUN_Y: the photo's sun (photo pixels; default the example's, 1194 663), END_X END_Y
#   where the drag ends (default 1250 735); KEYS: editor keys pressed before the drag (e.g.
#   "h l f": every effect), for measuring the latency with them.
# Exit 77 (ctest: skipped) when Xvfb or xdotool are missing (scripts/setup installs them).
# With SUNSHIFT_REQUIRE_ALL_TESTS=1 (scripts/test, hence CI, sets it after installing them) a
# missing tool fails the test instead: a skip there would hide that it never ran.
set -euo pipefail
sunshift=$1 photo=$2 out=$3 cache=$4
sun_x=${5:-1194} sun_y=${6:-663} end_x=${7:-1250} end_y=${8:-735} keys=${9:-}
for tool in Xvfb xdotool xwd xwdtopnm idiff oiiotool; do
    command -v "$tool" >/dev/null || { echo "editor test: $tool not installed (run scripts/setup)"; [ "${SUNSHIFT_REQUIRE_ALL_TESTS:-0}" = 1 ] && exit 1; exit 77; }
done
rm -rf "$out"
mkdir -p "$out"
log=$out/editor.log

xvfb_pid="" editor_pid=""
cleanup() {
    [ -n "$editor_pid" ] && kill "$editor_pid" 2>/dev/null || true
    [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
}
trap cleanup EXIT

fail() {
    echo "editor test: FAILED: $*"
    echo "--- editor log"; grep -v "^edit: frame" "$log" | tail -20 || true
    exit 1
}

# Without a display: exit 2 with one line.
set +e
err=$(env -u DISPLAY -u WAYLAND_DISPLAY "$sunshift" edit "$photo" -o "$out/nodisplay" 2>&1 >/dev/null)
rc=$?
set -e
[ "$rc" -eq 2 ] || fail "no display: exit $rc, wanted 2"
[ "$(printf '%s\n' "$err" | wc -l)" -eq 1 ] || fail "no display: more than one line: $err"
echo "no display: exit 2: $err"

# A display of our own: Xvfb picks a free number and writes it to fd 3.
exec 3>"$out/display"
Xvfb -displayfd 3 -screen 0 1600x1200x24 -nolisten tcp >"$out/xvfb.log" 2>&1 &
xvfb_pid=$!
for _ in $(seq 100); do [ -s "$out/display" ] && break; sleep 0.1; done
[ -s "$out/display" ] || fail "Xvfb did not start"
export DISPLAY=":$(head -1 "$out/display")"
echo "Xvfb on $DISPLAY"

# The editor; --verbose prints a line per frame shown (scale, render and latency).
"$sunshift" edit "$photo" -o "$out/session" --cache-dir "$cache" --verbose --exit-after 600 >"$log" 2>&1 &
editor_pid=$!

wait_for() {  # wait_for PATTERN SECONDS [FROM]: until a line after line FROM of the log matches
    local from=${3:-0}
    for _ in $(seq $(( $2 * 10 ))); do
        tail -n +"$((from + 1))" "$log" | grep -q -E "$1" && return 0
        kill -0 "$editor_pid" 2>/dev/null || fail "the editor exited while waiting for '$1'"
        sleep 0.1
    done
    fail "no '$1' in $2 s"
}

wait_for "^edit: window ready" 60
read -r ix iy scale < <(sed -n 's/^edit: window ready, image at \([0-9]*\),\([0-9]*\) size [0-9x]*, display scale \([0-9.]*\)/\1 \2 \3/p' "$log")
window=$(xdotool search --sync --name "sunshift edit" | head -1)
read -r wx wy < <(xdotool getwindowgeometry "$window" | sed -n 's/ *Position: \([0-9]*\),\([0-9]*\).*/\1 \2/p')
# The example's sun is at (1194, 663) photo pixels; display = photo x scale.
to_screen() { awk -v x="$1" -v y="$2" -v s="$scale" -v ox="$((wx + ix))" -v oy="$((wy + iy))" \
                  'BEGIN { printf "%d %d\n", ox + x * s, oy + y * s }'; }
if [ "$sun_x" = none ]; then  # a photo without a sun in view: the n key, the drag from above
    xdotool windowfocus --sync "$window" key n
    read -r sx sy < <(to_screen "$end_x" "$((end_y / 2))")
    echo "pressed n (no sun in view)"
else
    read -r sx sy < <(to_screen "$sun_x" "$sun_y")
    xdotool mousemove "$sx" "$sy" click 1
    echo "clicked the sun at screen $sx,$sy"
fi
wait_for "^edit: frame .* final 1$" 300   # analysed, tables loaded, the first full frame
for k in $keys; do
    lines=$(wc -l <"$log")
    xdotool windowfocus --sync "$window" key "$k"
    wait_for "^edit: frame .* final 1$" 120 "$lines"
done
frames_before=$(grep -c "^edit: frame" "$log" || true)

# Drag it down towards the mountains in 30 steps over about 1.5 s.
read -r ex ey < <(to_screen "$end_x" "$end_y")
xdotool mousemove "$sx" "$sy" mousedown 1
for i in $(seq 1 30); do
    px=$(( sx + (ex - sx) * i / 30 )) py=$(( sy + (ey - sy) * i / 30 ))
    xdotool mousemove "$px" "$py"
    sleep 0.05
done
xdotool mouseup 1
wait_for "^edit: frame .* final 1$" 120 "$(wc -l <"$log")"   # the full frame of the new sun
# f: the lens flare on (a key toggle; the saved command must carry it).
lines=$(wc -l <"$log")
xdotool windowfocus --sync "$window" key f
wait_for "^edit: frame .* final 1$" 120 "$lines"

# The README's screenshot: the whole screen, cropped to the window.
read -r ww wh < <(xdotool getwindowgeometry "$window" | sed -n 's/ *Geometry: \([0-9]*\)x\([0-9]*\)/\1 \2/p')
xwd -root -silent | xwdtopnm 2>/dev/null >"$out/screen.ppm"
oiiotool "$out/screen.ppm" --cut "${ww}x${wh}+${wx}+${wy}" --nosoftwareattrib -o "$out/editor.png"

xdotool windowfocus --sync "$window" key s
wait_for "^saved " 120
xdotool windowfocus --sync "$window" key q
for _ in $(seq 100); do kill -0 "$editor_pid" 2>/dev/null || break; sleep 0.1; done
wait "$editor_pid" || fail "the editor exited with $?"
editor_pid=""

# The saved image and command; the command reproduces the image bit for bit.
image=$(ls "$out"/session/*-001.png)
command_file=${image%.png}.txt
[ -f "$command_file" ] || fail "no command saved beside $image"
command=$(cat "$command_file")
echo "saved: $image"
echo "command: $command"
case "$command" in "sunshift render "*) ;; *) fail "the command is not a sunshift render: $command" ;; esac
flare_presses=1
for k in $keys; do [ "$k" = f ] && flare_presses=$((flare_presses + 1)); done
if [ $((flare_presses % 2)) -eq 1 ]; then
    case "$command" in *" --flare"*) ;; *) fail "the command lacks the --flare the f key turned on" ;; esac
else
    case "$command" in *" --flare"*) fail "the command has --flare, the f key turned it off" ;; esac
fi
args=${command#sunshift }
eval "set -- $args"
again=$out/again.png
argv=()
while [ $# -gt 0 ]; do
    if [ "$1" = "-o" ]; then argv+=(-o "$again"); shift 2; else argv+=("$1"); shift; fi
done
"$sunshift" "${argv[@]}" --quiet || fail "the saved command failed"
idiff -q "$image" "$again" >/dev/null || fail "the saved command does not reproduce the saved image"
echo "the saved command reproduces the image bit for bit"

# Drag-to-screen latency of the previews shown during the drag.
awk -v from="$frames_before" '/^edit: frame/ { n++; if (n > from && $5 == p) print $10 }' \
    p="$(grep -m1 '^edit: frame' "$log" | awk '{print $5}')" "$log" | sort -n >"$out/latency.txt"
count=$(wc -l <"$out/latency.txt")
[ "$count" -ge 3 ] || fail "only $count preview frames during the drag"
median=$(awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }' "$out/latency.txt")
p90=$(awk '{ a[NR] = $1 } END { print a[int(NR * 0.9 + 0.5)] }' "$out/latency.txt")
echo "drag: $count previews shown, drag-to-screen latency median $median ms, p90 $p90 ms"
echo "editor test: passed"
