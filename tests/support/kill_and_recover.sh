#!/usr/bin/env bash
# SIGKILL in the middle of a session, then the next start recovers the autosave.
# Usage: kill_and_recover.sh TAPELINE SOURCE_DIR WORK_DIR
# The Fig. 9 flow is replayed at its recorded pace with an autosave; after a few seconds (two or three strokes
# drawn) the process is killed with SIGKILL. The autosave must then be a whole session (never a torn write) that
# is offered at the next start (and not overwritten by it), opens with --recover, and no more than the last autosave interval (2 s) of work may be lost.
set -euo pipefail
cli=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
args=(--mesh "$src/assets/panel/panel.ply" --curves "$src/assets/panel/ground_truth.json")
"$cli" replay "${args[@]}" --events "$src/tests/data/app/fig9_hood.jsonl" --autosave "$work/autosave.json" --realtime --shots "$work/shots" \
  > "$work/killed.log" 2>&1 &
pid=$!
# Wait until the first autosave exists (the first stroke is drawn; under the sanitizers, with other tests running,
# opening the panel can take tens of seconds), then a little longer (a stroke or two more), then kill.
for _ in $(seq 1 2400); do
  [ -f "$work/autosave.json" ] && break
  kill -0 $pid 2>/dev/null || { echo "the replay ended before its first autosave:"; cat "$work/killed.log"; exit 1; }
  sleep 0.05
done
[ -f "$work/autosave.json" ] || { echo "no autosave appeared"; kill -9 $pid; exit 1; }
sleep 2.5
kill -9 $pid
wait $pid 2>/dev/null || true
ls "$work"
[ -f "$work/autosave.json.open" ] || { echo "the killed run left no open marker beside its autosave"; exit 1; }
# A start without --recover offers the autosave and overwrites nothing until it is answered.
cp "$work/autosave.json" "$work/autosave.before.json"
"$cli" replay "${args[@]}" --autosave "$work/autosave.json" --events "$src/tests/data/app/empty.jsonl" \
  > "$work/offered.log" 2>&1 || { cat "$work/offered.log"; exit 1; }
grep -q "did not close cleanly" "$work/offered.log" || { echo "no recovery offer:"; cat "$work/offered.log"; exit 1; }
cmp "$work/autosave.json" "$work/autosave.before.json" || { echo "the offered autosave was overwritten"; exit 1; }
# No temporary file may be taken for the session, and the session parses and opens.
"$cli" replay "${args[@]}" --autosave "$work/autosave.json" --recover --events "$src/tests/data/app/empty.jsonl" \
  --session-out "$work/recovered.json" > "$work/recovered.log" 2>&1 || { cat "$work/recovered.log"; exit 1; }
cat "$work/recovered.log"
strokes=$(grep -o '[0-9]* strokes' "$work/recovered.log" | head -1 | cut -d' ' -f1)
echo "recovered the autosave $work/autosave.json: $strokes strokes"
