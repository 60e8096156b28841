#!/usr/bin/env bash
# Compare two hash files of tools/regress/hash_outputs.sh (docs/regression.md):
#
#   tools/regress/compare.sh BEFORE AFTER
#
# Prints every file whose hash differs, and every file present in only one of them; exit 0 if
# the two list the same files with the same hashes, 1 if not, 2 on a usage or input error.
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: tools/regress/compare.sh BEFORE AFTER (hash files of tools/regress/hash_outputs.sh)" >&2
  exit 2
fi
for f in "$1" "$2"; do
  [ -f "$f" ] || { echo "compare.sh: $f: no such file" >&2; exit 2; }
  if grep -qvE '^[0-9a-f]{64}  [^ ].*$' "$f"; then
    line=$(grep -nvE '^[0-9a-f]{64}  [^ ].*$' "$f" | head -1 | cut -d: -f1)
    echo "compare.sh: $f: line $line: expected '<sha256>  <path>'" >&2
    exit 2
  fi
done

/usr/bin/python3 - "$1" "$2" << 'EOF'
import sys

def read(p):
    with open(p) as f:
        return dict(reversed(line.rstrip("\n").split("  ", 1)) for line in f)

before, after = read(sys.argv[1]), read(sys.argv[2])
changed = sorted(p for p in before.keys() & after.keys() if before[p] != after[p])
gone = sorted(before.keys() - after.keys())
new = sorted(after.keys() - before.keys())
for p in changed:
    print("differs  " + p)
for p in gone:
    print("only in %s  %s" % (sys.argv[1], p))
for p in new:
    print("only in %s  %s" % (sys.argv[2], p))
n = len(changed) + len(gone) + len(new)
if n:
    print("compare.sh: %d of %d files differ (%d changed, %d only before, %d only after)"
          % (n, len(before.keys() | after.keys()), len(changed), len(gone), len(new)), file=sys.stderr)
    sys.exit(1)
print("compare.sh: all %d files identical" % len(before), file=sys.stderr)
EOF
