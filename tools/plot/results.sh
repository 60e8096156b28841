#!/bin/sh
# Regenerates docs/results.md and its charts from the committed benchmark CSVs:
# the solver sections from docs/results/solvers/*.csv (plot_bench.py, which rewrites the file),
# then the scene sections from docs/results/scenes/*.csv (plot_scenes.py, between its markers).
#   tools/plot/results.sh                      # charts + report from the committed CSVs
#   tools/plot/results.sh -- CMD ARGS...       # first run the solver benchmark CMD (e.g.
#       build/bin/tof bench solvers --out docs/results/solvers), record it in its commands.txt
#   tools/plot/results.sh --scenes -- CMD ARGS...   # first run the scene benchmark CMD (e.g.
#       build/bin/tof bench scenes --out docs/results/scenes --work out/bench-scenes), record it
#       in docs/results/scenes/commands.txt
# Needs Debian's /usr/bin/python3 with python3-matplotlib (apt-get install -y python3-matplotlib).
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
DATA="$ROOT/docs/results/solvers"
SCENES="$ROOT/docs/results/scenes"
RUN_DIR=""
if [ "${1:-}" = "--scenes" ]; then
  RUN_DIR="$SCENES"
  shift
elif [ "${1:-}" = "--" ]; then
  RUN_DIR="$DATA"
fi
if [ -n "$RUN_DIR" ]; then
  [ "${1:-}" = "--" ] || { echo "results.sh: expected -- CMD ARGS..." >&2; exit 2; }
  shift
  mkdir -p "$RUN_DIR"
  START=$(date +%s)
  "$@"
  END=$(date +%s)
  printf '%s    # %ss wall, %s\n' "$*" "$((END - START))" "$(date -u +%Y-%m-%dT%H:%MZ)" >> "$RUN_DIR/commands.txt"
fi
if ! /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  echo "results.sh: /usr/bin/python3 lacks matplotlib: apt-get install -y python3-matplotlib" >&2
  exit 1
fi
/usr/bin/python3 "$ROOT/tools/plot/plot_bench.py" "$DATA" --fig-dir "$DATA/fig" --results "$ROOT/docs/results.md"
if [ -f "$SCENES/scoreboard.csv" ] || [ -f "$SCENES/continuous.csv" ]; then
  /usr/bin/python3 "$ROOT/tools/plot/plot_scenes.py" "$SCENES" --fig-dir "$SCENES/fig" --results "$ROOT/docs/results.md"
fi
