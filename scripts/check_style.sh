#!/usr/bin/env bash
# Keeps the house: every C++ file formatted by the checked-in .clang-format, and no function over
# MAX_FUNCTION_LINES nor source file over MAX_FILE_LINES in the product's folders (measured as the brief's
# ctags listing measures them: a function from its first line to its last).
# Usage: scripts/check_style.sh            (scripts/test.sh runs it first; exit 1 names every offender)
set -euo pipefail
cd "$(dirname "$0")/.."
MAX_FUNCTION_LINES=150
MAX_FILE_LINES=900
FOLDERS=(geometry input engine app bench)
status=0

echo "== style: clang-format =="
mapfile -t cpp < <(git ls-files '*.cpp' '*.hpp' '*.h')
if ! clang-format --dry-run --Werror "${cpp[@]}"; then
  echo "style: the files above are not formatted; run: git ls-files '*.cpp' '*.hpp' '*.h' | xargs clang-format -i"
  status=1
fi

echo "== style: function and file sizes =="
# Every function (from the brief's ctags listing) and file over a limit, then each compared with the debt list.
{
  ctags -R --languages=C++ --kinds-C++=f --fields=+ne -x --_xformat='%{end} %{line} %F %N' "${FOLDERS[@]}" |
    awk -v max="$MAX_FUNCTION_LINES" '{ n = $1 - $2 + 1; if (n > max) printf "function %s %s %d\n", $3, $4, n }'
  git ls-files "${FOLDERS[@]}" | grep -E '\.(cpp|hpp|h)$' | xargs wc -l |
    awk -v max="$MAX_FILE_LINES" '$2 != "total" && $1 > max { printf "file %s %d\n", $2, $1 }'
} > "$(dirname "$0")/.style_now.tmp"
python3 - "$(dirname "$0")/.style_now.tmp" scripts/style_debt.txt <<'PY' || status=1
import sys
now, debt = {}, {}
for line in open(sys.argv[1]):
    f = line.split()
    now[tuple(f[:-1])] = int(f[-1])
for line in open(sys.argv[2]):
    if line.strip() and not line.startswith('#'):
        f = line.split()
        debt[tuple(f[:-1])] = int(f[-1])
bad = 0
for key, n in sorted(now.items()):
    what = ' '.join(key[1:])
    if key not in debt:
        print(f"style: {key[0]} {what}: {n} lines, over the limit (split it into named steps)"); bad = 1
    elif n > debt[key]:
        print(f"style: {key[0]} {what}: {n} lines, grew from {debt[key]} (scripts/style_debt.txt)"); bad = 1
    else:
        print(f"style: debt: {key[0]} {what}: {n} lines (listed in scripts/style_debt.txt, still to split)")
for key in sorted(set(debt) - set(now)):
    print(f"style: {key[0]} {' '.join(key[1:])} is under the limit now: delete its line in scripts/style_debt.txt"); bad = 1
sys.exit(bad)
PY
rm -f "$(dirname "$0")/.style_now.tmp"
[ "$status" -eq 0 ] && echo "style: ${#cpp[@]} files formatted; no function over $MAX_FUNCTION_LINES lines and no file over $MAX_FILE_LINES beyond the listed debt"
exit "$status"
