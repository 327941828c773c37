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
long_functions=$(ctags -R --languages=C++ --kinds-C++=f --fields=+ne -x --_xformat='%{end} %{line} %F %N' "${FOLDERS[@]}" |
  awk -v max="$MAX_FUNCTION_LINES" '{ n = $1 - $2 + 1; if (n > max) printf "  %s:%s %s: %d lines\n", $3, $2, $4, n }')
if [ -n "$long_functions" ]; then
  echo "style: functions over $MAX_FUNCTION_LINES lines (split them into named steps):"
  echo "$long_functions"
  status=1
fi
long_files=$(git ls-files "${FOLDERS[@]}" | grep -E '\.(cpp|hpp|h)$' | xargs wc -l |
  awk -v max="$MAX_FILE_LINES" '$2 != "total" && $1 > max { printf "  %s: %d lines\n", $2, $1 }')
if [ -n "$long_files" ]; then
  echo "style: source files over $MAX_FILE_LINES lines (one algorithm per file):"
  echo "$long_files"
  status=1
fi
[ "$status" -eq 0 ] && echo "style: ${#cpp[@]} files formatted; no function over $MAX_FUNCTION_LINES lines, no file over $MAX_FILE_LINES"
exit "$status"
