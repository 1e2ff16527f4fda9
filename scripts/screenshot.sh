#!/usr/bin/env bash
# Screenshot smoke test of the editor window: starts `riss` (no subcommand) on a virtual X
# server (Xvfb) with the lavapipe CPU Vulkan driver, drives it with xdotool (select, move,
# triangle mode, maximise, undo), saves a screenshot after each step and checks that every
# step changed what it should.
#
#   scripts/screenshot.sh                        # uses target/debug/riss (built if missing)
#   RISS_BIN=target/release/riss scripts/screenshot.sh
#
# Environment:
#   RISS_BIN        the binary (default target/debug/riss; built with cargo if missing)
#   SCREENSHOT_DIR  where the PNGs go (default target/screenshots)
#   WINDOW_TIMEOUT  seconds to wait for the window (default 60)
#   DRAW_TIMEOUT    seconds to wait, after that, for the four views to be drawn (default 60;
#                   lavapipe is slow with a debug build)
#   STEP_TIMEOUT    seconds to wait for each step's frame (default 30)
#   MIN_*           the check thresholds below
set -euo pipefail
cd "$(dirname "$0")/.."

RISS_BIN=${RISS_BIN:-target/debug/riss}
SCREENSHOT_DIR=${SCREENSHOT_DIR:-target/screenshots}
WINDOW_TIMEOUT=${WINDOW_TIMEOUT:-60}
DRAW_TIMEOUT=${DRAW_TIMEOUT:-60}
STEP_TIMEOUT=${STEP_TIMEOUT:-30}

# Layout of the editor window (egui points = pixels at scale 1), see crates/app/src/ui:
# menu bar on top, status bar at the bottom, the panel column on the right, the view area
# split in half both ways, each pane with a header. Measured on the 1400x900 window.
MENU_H=24
STATUS_H=25
PANEL_W=400
HEADER_H=24
INSET=8 # kept away from splitters and pane borders in every region

# Check thresholds. A drawn pane measures about 0.13..0.26 and 0.10..0.55 on the default
# scene; an undrawn one (flat colour) 0 and 0.
MIN_STDDEV=${MIN_STDDEV:-0.04}           # pane image: standard deviation of the grey levels (0..1)
MIN_MODEL_FRAC=${MIN_MODEL_FRAC:-0.01}   # pane image: share of pixels far from its background colour
MODEL_FUZZ=25%                           # "far from the background": colour distance above this
DIFF_FUZZ=8%                             # two screenshots differ at a pixel: colour distance above this
MIN_DIFF_PIXELS=${MIN_DIFF_PIXELS:-200}  # 02 vs 01, 03 vs 02, 04 vs 03 (top-left pane): changed pixels
MIN_MAX_FRAC=${MIN_MAX_FRAC:-0.05}       # 05 vs 01: share of changed pixels in each other pane

log() { echo "screenshot.sh: $*"; }
fail() {
    echo "screenshot.sh: FAILED: $*" >&2
    if [ -n "${RISS_LOG:-}" ] && [ -s "$RISS_LOG" ]; then
        echo "---- last lines of the riss log ($RISS_LOG) ----" >&2
        tail -n 30 "$RISS_LOG" >&2
    fi
    exit 1
}

# ----- 1. system packages ---------------------------------------------------------------
missing=()
command -v Xvfb >/dev/null 2>&1 || missing+=(xvfb)
command -v xdotool >/dev/null 2>&1 || missing+=(xdotool)
{ command -v import && command -v compare && { command -v convert || command -v magick; }; } \
    >/dev/null 2>&1 || missing+=(imagemagick)
for pkg in mesa-vulkan-drivers libvulkan1 libxcursor1 libxi6 libxkbcommon-x11-0; do
    dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    log "installing ${missing[*]}"
    sudo=()
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null 2>&1 || fail "missing packages ${missing[*]} and not root"
        sudo=(sudo)
    fi
    "${sudo[@]}" apt-get update -qq
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi
if command -v magick >/dev/null 2>&1; then IM=(magick); else IM=(convert); fi

# ----- 2. the binary ----------------------------------------------------------------------
if [ ! -x "$RISS_BIN" ]; then
    case "$RISS_BIN" in
        *release*) log "building $RISS_BIN"; cargo build -p riss --locked --release ;;
        *) log "building $RISS_BIN"; cargo build -p riss --locked ;;
    esac
    [ -x "$RISS_BIN" ] || fail "$RISS_BIN does not exist after cargo build"
fi
RISS_BIN=$(realpath "$RISS_BIN")
mkdir -p "$SCREENSHOT_DIR"
SCREENSHOT_DIR=$(realpath "$SCREENSHOT_DIR")
rm -f "$SCREENSHOT_DIR"/0[1-6]-*.png

# ----- 3. X server and a fresh home --------------------------------------------------------
WORK=$(mktemp -d "${TMPDIR:-/tmp}/riss-screenshot.XXXXXX")
RISS_LOG=$SCREENSHOT_DIR/riss.log
XVFB_PID=
RISS_PID=
cleanup() {
    local rc=$?
    set +e
    if [ -n "$RISS_PID" ]; then kill "$RISS_PID" 2>/dev/null; wait "$RISS_PID" 2>/dev/null; fi
    if [ -n "$XVFB_PID" ]; then kill "$XVFB_PID" 2>/dev/null; wait "$XVFB_PID" 2>/dev/null; fi
    rm -rf "$WORK"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

display=
for n in $(seq 99 199); do
    [ -e "/tmp/.X$n-lock" ] || [ -e "/tmp/.X11-unix/X$n" ] && continue
    Xvfb ":$n" -screen 0 1600x1000x24 -nolisten tcp >"$WORK/xvfb.log" 2>&1 &
    XVFB_PID=$!
    for _ in $(seq 50); do
        kill -0 "$XVFB_PID" 2>/dev/null || break
        if DISPLAY=":$n" xdotool getdisplaygeometry >/dev/null 2>&1; then
            display=":$n"
            break
        fi
        sleep 0.1
    done
    [ -n "$display" ] && break
    kill "$XVFB_PID" 2>/dev/null || true
    wait "$XVFB_PID" 2>/dev/null || true
    XVFB_PID=
done
[ -n "$display" ] || fail "could not start Xvfb on any display :99..:199 ($(cat "$WORK/xvfb.log"))"
export DISPLAY=$display
log "Xvfb on $DISPLAY"

mkdir -p "$WORK/home" "$WORK/config" "$WORK/data" "$WORK/cache" "$WORK/state" "$WORK/runtime"
chmod 700 "$WORK/runtime"
export HOME=$WORK/home XDG_CONFIG_HOME=$WORK/config XDG_DATA_HOME=$WORK/data
export XDG_CACHE_HOME=$WORK/cache XDG_STATE_HOME=$WORK/state XDG_RUNTIME_DIR=$WORK/runtime
export WGPU_BACKEND=vulkan
unset WAYLAND_DISPLAY WAYLAND_SOCKET

# ----- helpers ------------------------------------------------------------------------------
xdo() { xdotool "$@" 2> >(grep -v 'XGetInputFocus returned the focused window' >&2); }

# shot FILE: the window's pixels.
shot() {
    import -window root "$WORK/root.png"
    "${IM[@]}" "$WORK/root.png" -crop "${WIN_W}x${WIN_H}+${WIN_X}+${WIN_Y}" +repage "$1"
}

# crop FILE W H X Y OUT
crop() { "${IM[@]}" "$1" -crop "${2}x${3}+${4}+${5}" +repage "$6"; }

# Pane regions (window coordinates), from the window size and the layout constants.
# pane_rect I [header]: "W H X Y" of pane I's image (0 top-left, 1 top-right, 2 bottom-left,
# 3 bottom-right), shrunk by INSET; with "header", the whole pane including its header.
pane_rect() {
    local i=$1 vx0=0 vx1=$((WIN_W - PANEL_W)) vy0=$MENU_H vy1=$((WIN_H - STATUS_H))
    local mx=$(((vx0 + vx1) / 2)) my=$(((vy0 + vy1) / 2)) x0 x1 y0 y1
    case $i in
        0) x0=$vx0 x1=$mx y0=$vy0 y1=$my ;;
        1) x0=$mx x1=$vx1 y0=$vy0 y1=$my ;;
        2) x0=$vx0 x1=$mx y0=$my y1=$vy1 ;;
        3) x0=$mx x1=$vx1 y0=$my y1=$vy1 ;;
    esac
    [ "${2:-}" = header ] || y0=$((y0 + HEADER_H))
    echo "$((x1 - x0 - 2 * INSET)) $((y1 - y0 - 2 * INSET)) $((x0 + INSET)) $((y0 + INSET))"
}
PANE_NAMES=("top-left (Aufriss/Front)" "top-right (Kreuzriss/Side)" "bottom-left (Grundriss/Top)"
    "bottom-right (Perspective)")

# Most common colour of an image, as "r,g,b" (0..255).
mode_colour() {
    "${IM[@]}" "$1" -depth 8 -format %c histogram:info:- |
        sort -rn | head -n 1 | sed -E 's/.*\(([0-9.]+),([0-9.]+),([0-9.]+).*/\1,\2,\3/' |
        awk -F, '{printf "%d,%d,%d\n", $1, $2, $3}'
}

# pane_stats FILE I: "stddev model_fraction" of pane I's image region.
pane_stats() {
    local rect c sd bg model
    read -r -a rect <<<"$(pane_rect "$2")"
    c=$WORK/pane.png
    crop "$1" "${rect[@]}" "$c"
    sd=$("${IM[@]}" "$c" -colorspace Gray -format '%[fx:standard_deviation]' info:)
    bg=$(mode_colour "$c")
    model=$(compare -metric AE -fuzz "$MODEL_FUZZ" "$c" \
        \( -size "${rect[0]}x${rect[1]}" "xc:rgb($bg)" \) null: 2>&1 >/dev/null | awk '{print $1}') || true
    awk -v sd="$sd" -v m="$model" -v a="$((rect[0] * rect[1]))" 'BEGIN{printf "%.4f %.4f\n", sd, m / a}'
}

# views_drawn FILE [quiet]: every pane's image region passes the stddev and model checks.
views_drawn() {
    local i s ok=0
    for i in 0 1 2 3; do
        read -r -a s <<<"$(pane_stats "$1" "$i")"
        if awk -v sd="${s[0]}" -v m="${s[1]}" -v a="$MIN_STDDEV" -v b="$MIN_MODEL_FRAC" \
            'BEGIN{exit !(sd > a && m > b)}'; then
            [ -n "${2:-}" ] || log "  ${PANE_NAMES[$i]}: stddev ${s[0]}, model pixels ${s[1]}: ok"
        else
            [ -n "${2:-}" ] || log "  ${PANE_NAMES[$i]}: stddev ${s[0]} (min $MIN_STDDEV), model pixels ${s[1]} (min $MIN_MODEL_FRAC): NOT DRAWN"
            ok=1
        fi
    done
    return $ok
}

# diff_pixels A B "W H X Y": pixels of the region that differ by more than DIFF_FUZZ.
diff_pixels() {
    local r
    read -r -a r <<<"$3"
    crop "$1" "${r[@]}" "$WORK/da.png"
    crop "$2" "${r[@]}" "$WORK/db.png"
    compare -metric AE -fuzz "$DIFF_FUZZ" "$WORK/da.png" "$WORK/db.png" null: 2>&1 >/dev/null |
        awk '{printf "%d\n", $1}' || true
}

# settle OUT [PREVIOUS]: waits (up to STEP_TIMEOUT) until the window differs from PREVIOUS
# (when given) and then shows the same picture twice in a row; saves it as OUT.
settle() {
    local out=$1 prev=${2:-} deadline=$((SECONDS + STEP_TIMEOUT)) n
    sleep 0.5
    shot "$WORK/s1.png"
    if [ -n "$prev" ]; then
        while [ "$(diff_pixels "$prev" "$WORK/s1.png" "$WIN_W $WIN_H 0 0")" -eq 0 ] &&
            [ $SECONDS -lt $deadline ]; do
            sleep 0.5
            shot "$WORK/s1.png"
        done
    fi
    while [ $SECONDS -lt $deadline ]; do
        sleep 1
        shot "$WORK/s2.png"
        n=$(diff_pixels "$WORK/s1.png" "$WORK/s2.png" "$WIN_W $WIN_H 0 0")
        mv "$WORK/s2.png" "$WORK/s1.png"
        [ "$n" -eq 0 ] && break
    done
    cp "$WORK/s1.png" "$out"
}

# find_block FILE I TARGET PX PY MAXDIST: the centre "x y" (window coordinates) of the 8x8
# block of pane I's image nearest to (PX, PY) that lies inside a surface (its four
# neighbours have about its mean colour) and whose mean colour is, with TARGET "bg", more
# than 60 away from the pane's background colour, or with TARGET "r,g,b", within MAXDIST
# of that colour. Empty when there is none.
BLOCK=8
find_block() {
    local rect c bg
    read -r -a rect <<<"$(pane_rect "$2")"
    rect[0]=$((rect[0] - rect[0] % BLOCK)) rect[1]=$((rect[1] - rect[1] % BLOCK))
    c=$WORK/find.png
    crop "$1" "${rect[@]}" "$c"
    bg=$(mode_colour "$c")
    "${IM[@]}" "$c" -scale "$((rect[0] / BLOCK))x$((rect[1] / BLOCK))!" -depth 8 txt:- |
        awk -v bg="$bg" -v target="$3" -v px="$4" -v py="$5" -v maxd="$6" \
            -v ox="${rect[2]}" -v oy="${rect[3]}" -v bs="$BLOCK" '
        function dist3(i, j, a) { return sqrt((R[i,j]-a[1])^2 + (G[i,j]-a[2])^2 + (B[i,j]-a[3])^2) }
        function near(i, j, k, l) {
            if (!((k, l) in R)) return 0
            return sqrt((R[i,j]-R[k,l])^2 + (G[i,j]-G[k,l])^2 + (B[i,j]-B[k,l])^2) <= 30
        }
        /^[0-9]/ {
            split($1, xy, /[,:]/)
            s = $2; gsub(/[()]/, "", s); split(s, c, ",")
            R[xy[1], xy[2]] = c[1]; G[xy[1], xy[2]] = c[2]; B[xy[1], xy[2]] = c[3]
        }
        END {
            split(bg, b, ","); if (target != "bg") split(target, t, ","); best = -1
            for (key in R) {
                split(key, ij, SUBSEP); i = ij[1]; j = ij[2]
                if (target == "bg") { if (dist3(i, j, b) <= 60) continue }
                else if (dist3(i, j, t) > maxd) continue
                if (!(near(i, j, i-1, j) && near(i, j, i+1, j) && near(i, j, i, j-1) && near(i, j, i, j+1))) continue
                x = ox + i * bs + bs / 2; y = oy + j * bs + bs / 2
                d = (x - px)^2 + (y - py)^2
                if (best < 0 || d < best) { best = d; bx = x; by = y }
            }
            if (best >= 0) printf "%d %d\n", bx, by
        }'
}

# Mean colour "r,g,b" of the 8x8 block centred at (X, Y) of FILE.
block_colour() {
    "${IM[@]}" "$1" -crop "${BLOCK}x${BLOCK}+$(($2 - BLOCK / 2))+$(($3 - BLOCK / 2))" +repage \
        -scale 1x1! -depth 8 txt:- | awk '/^0,0/{s=$2; gsub(/[()]/, "", s); print s}' |
        awk -F, '{printf "%d,%d,%d\n", $1, $2, $3}'
}

# Pointer and keys go through XTEST (xdotool without --window): winit ignores synthetic
# events. There is no window manager to give the window the keyboard focus, and without
# it keys get lost now and then, so keys() sets the focus first.
move_to() { xdo mousemove "$((WIN_X + $1))" "$((WIN_Y + $2))"; sleep 0.3; }
click_at() { move_to "$1" "$2"; xdo click 1; }
keys() {
    local k
    xdo windowfocus "$WIN" 2>/dev/null || true
    for k in "$@"; do xdo key "$k"; sleep 0.3; done
}

# ----- 4. start the editor -----------------------------------------------------------------
log "starting $RISS_BIN (log: $RISS_LOG)"
"$RISS_BIN" >"$RISS_LOG" 2>&1 &
RISS_PID=$!
WIN=
deadline=$((SECONDS + WINDOW_TIMEOUT))
while [ -z "$WIN" ]; do
    kill -0 "$RISS_PID" 2>/dev/null || fail "riss exited before showing its window"
    [ $SECONDS -lt $deadline ] || fail "no visible window named 'riss' after $WINDOW_TIMEOUT s"
    WIN=$(timeout 2 xdotool search --sync --onlyvisible --name riss 2>/dev/null | head -n 1) || true
done
eval "$(xdotool getwindowgeometry --shell "$WIN")"
WIN_X=$X WIN_Y=$Y WIN_W=$WIDTH WIN_H=$HEIGHT
unset X Y WIDTH HEIGHT SCREEN WINDOW
log "window $WIN: ${WIN_W}x${WIN_H} at $WIN_X,$WIN_Y"
[ "$WIN_W" -ge 800 ] && [ "$WIN_H" -ge 500 ] || fail "window too small (${WIN_W}x${WIN_H})"
xdo windowfocus "$WIN" 2>/dev/null || true

deadline=$((SECONDS + DRAW_TIMEOUT))
until shot "$WORK/start.png" && views_drawn "$WORK/start.png" quiet; do
    kill -0 "$RISS_PID" 2>/dev/null || fail "riss exited while starting"
    if [ $SECONDS -ge $deadline ]; then
        cp "$WORK/start.png" "$SCREENSHOT_DIR/01-start.png"
        views_drawn "$WORK/start.png" || true
        fail "the views were not drawn within $DRAW_TIMEOUT s (see $SCREENSHOT_DIR/01-start.png)"
    fi
    sleep 2
done
log "views drawn after $((SECONDS - deadline + DRAW_TIMEOUT)) s"
S=$SCREENSHOT_DIR
settle "$S/01-start.png"
log "01-start.png:"
views_drawn "$S/01-start.png" || fail "01-start.png: not every view is drawn"

# ----- 5. interactions and checks ------------------------------------------------------------
read -r -a tl <<<"$(pane_rect 0)"
read -r -a br <<<"$(pane_rect 3)"
tl_cx=$((tl[2] + tl[0] / 2)) tl_cy=$((tl[3] + tl[1] / 2))
region_tl="$(pane_rect 0 header)"

# 02: click the part nearest the centre of the Front view.
read -r px py <<<"$(find_block "$S/01-start.png" 0 bg "$tl_cx" "$tl_cy" 0)"
[ -n "${px:-}" ] || fail "01-start.png: no model pixel in the top-left pane to click"
log "clicking the part at $px,$py in the Front view"
click_at "$px" "$py"
settle "$S/02-selected.png" "$S/01-start.png"
n=$(diff_pixels "$S/01-start.png" "$S/02-selected.png" "$region_tl")
log "02-selected.png: $n pixels of the top-left pane changed (min $MIN_DIFF_PIXELS)"
[ "$n" -ge "$MIN_DIFF_PIXELS" ] || fail "02-selected.png: clicking a part showed no selection highlight"

# 03: move it 1 along X (typed value). The colour of the selected part (highlighted) where
# it was clicked is looked for in 03 to click it again in 04.
read -r sx sy <<<"$(find_block "$S/02-selected.png" 0 bg "$px" "$py" 0)"
sx=${sx:-$px} sy=${sy:-$py}
picked=$(block_colour "$S/02-selected.png" "$sx" "$sy")
keys g x 1 Return
settle "$S/03-moved.png" "$S/02-selected.png"
n=$(diff_pixels "$S/02-selected.png" "$S/03-moved.png" "$region_tl")
log "03-moved.png: $n pixels of the top-left pane changed (min $MIN_DIFF_PIXELS)"
[ "$n" -ge "$MIN_DIFF_PIXELS" ] || fail "03-moved.png: g x 1 Enter did not move the selection"

# 04: triangle mode, click the selected part where it is now (the block of the colour that
# was under the first click, nearest to it).
read -r qx qy <<<"$(find_block "$S/03-moved.png" 0 "$picked" "$sx" "$sy" 24)"
if [ -z "${qx:-}" ]; then
    log "04: no block of the selected colour ($picked) found; clicking the first point again"
    qx=$px qy=$py
fi
keys Tab
settle "$WORK/tab.png" "$S/03-moved.png"
log "clicking the selected part at $qx,$qy in triangle mode"
click_at "$qx" "$qy"
settle "$S/04-triangles.png" "$WORK/tab.png"
n=$(diff_pixels "$S/03-moved.png" "$S/04-triangles.png" "$region_tl")
log "04-triangles.png: $n pixels of the top-left pane changed (min $MIN_DIFF_PIXELS)"
[ "$n" -ge "$MIN_DIFF_PIXELS" ] || fail "04-triangles.png: Tab and a click showed no triangle selection"

# 05: maximise the Perspective view.
move_to "$((br[2] + br[0] / 2))" "$((br[3] + br[1] / 2))"
keys ctrl+space
settle "$S/05-maximised.png" "$S/04-triangles.png"
for i in 0 1 2; do
    r=$(pane_rect "$i" header)
    read -r -a rr <<<"$r"
    n=$(diff_pixels "$S/01-start.png" "$S/05-maximised.png" "$r")
    frac=$(awk -v n="$n" -v a="$((rr[0] * rr[1]))" 'BEGIN{printf "%.4f", n / a}')
    log "05-maximised.png: ${PANE_NAMES[$i]} region: $frac of its pixels changed since 01 (min $MIN_MAX_FRAC)"
    awk -v f="$frac" -v m="$MIN_MAX_FRAC" 'BEGIN{exit !(f >= m)}' ||
        fail "05-maximised.png: the ${PANE_NAMES[$i]} pane still shows what it showed in 01: the Perspective view did not maximise"
done

# 06: restore the layout, back to object mode, undo.
keys ctrl+space
settle "$WORK/restored.png" "$S/05-maximised.png"
n=$(diff_pixels "$S/05-maximised.png" "$WORK/restored.png" "$(pane_rect 1 header)")
[ "$n" -ge "$MIN_DIFF_PIXELS" ] || fail "ctrl+space again did not restore the four views"
keys Tab
settle "$WORK/objects.png" "$WORK/restored.png"
keys ctrl+z
STEP_TIMEOUT=15 settle "$S/06-undo.png" "$WORK/objects.png"
log "06-undo.png:"
views_drawn "$S/06-undo.png" || fail "06-undo.png: the four views are not back"
# What ctrl+z reverts depends on the history, so no change only warns.
n=$(diff_pixels "$WORK/objects.png" "$S/06-undo.png" "$WIN_W $WIN_H 0 0")
log "06-undo.png: $n pixels of the window changed by ctrl+z"
[ "$n" -ge "$MIN_DIFF_PIXELS" ] || log "WARNING: ctrl+z changed nothing on screen (keyboard focus on a widget?)"

kill -0 "$RISS_PID" 2>/dev/null || fail "riss exited during the interactions"
log "all checks passed; screenshots in $S:"
ls -1 "$S"/0[1-6]-*.png
