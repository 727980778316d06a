#!/usr/bin/env bash
# Tests the HTML plan player (`clamber render --html`) in a real browser: headless Chromium.
#
#   tests/browser/viewer.sh [path/to/clamber]
#
# Plans paper-1, renders the player, and in Chromium: opens it at two frames through the scrubber's input
# handler (`#frame=N`), checks that the page reports each frame and no script error, that the two screenshots
# differ and are not blank, that Play advances the frame, and that the console logged no error. Needs
# Chromium (Debian: `apt-get install chromium`); exits 77 (skipped) without it. No network is used: the page
# is opened from file://.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-target/release/clamber}
browser=$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)
if [ -z "$browser" ]; then
  echo "viewer test skipped: no Chromium on this machine"
  exit 77
fi
[ -x "$bin" ] || cargo build --release --quiet
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" plan fixtures/problems/paper-1.ron --out "$work/plan.json" --no-times > /dev/null
"$bin" render "$work/plan.json" --html "$work/plan.html" > /dev/null
# Flags from the machine's notes: no sandbox as root, and no background networking on a closed network.
chrome=("$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
  --disable-component-update --disable-sync --user-data-dir="$work/profile" --window-size=1300,900)
status() { # the page's #status after it ran, for address $1
  "${chrome[@]}" --virtual-time-budget="${2:-500}" --dump-dom "file://$work/plan.html$1" 2> /dev/null |
    sed -n 's/.*<pre id="status">\([^<]*\)<.*/\1/p'
}
frames=$(python3 -c "import json; print(sum(len(m['waypoints']) for m in json.load(open('$work/plan.json'))['motions']))")
mid=$((frames / 2))
fail=0
check() { if [ "$1" = ok ]; then echo "ok: $2"; else echo "FAIL: $2"; fail=1; fi; }
s0=$(status "#frame=0"); sm=$(status "#frame=$mid")
[[ $s0 == "frame 0 / $((frames - 1)),"*"errors 0"* ]] && r=ok || r=no; check $r "frame 0 shown, no script error ($s0)"
[[ $sm == "frame $mid / $((frames - 1)),"*"errors 0"* ]] && r=ok || r=no; check $r "the scrubber steps to frame $mid ($sm)"
"${chrome[@]}" --screenshot="$work/a.png" "file://$work/plan.html#frame=0" 2> /dev/null
"${chrome[@]}" --enable-logging=stderr --v=0 --screenshot="$work/b.png" "file://$work/plan.html#frame=$mid" 2> "$work/console.log"
size_a=$(stat -c %s "$work/a.png"); size_b=$(stat -c %s "$work/b.png")
[ "$size_a" -gt 20000 ] && [ "$size_b" -gt 20000 ] && r=ok || r=no
check $r "screenshots are drawn, not blank ($size_a and $size_b bytes)"
cmp -s "$work/a.png" "$work/b.png" && r=no || r=ok; check $r "the drawn frame changes with the scrubber"
played=$(status "#frame=0&play" 3000)
n=$(sed -n 's/^frame \([0-9]*\) .*/\1/p' <<< "$played")
[ -n "$n" ] && [ "$n" -gt 0 ] && r=ok || r=no; check $r "Play advances the frame ($played)"
grep -E 'CONSOLE' "$work/console.log" > "$work/errors.log" && r=no || r=ok
check $r "nothing on the console$( [ -s "$work/errors.log" ] && echo ": $(head -3 "$work/errors.log")")"
if [ "$fail" = 0 ]; then echo "viewer test: 6 passed, 0 failed"; else echo "viewer test: failed"; fi
exit "$fail"
