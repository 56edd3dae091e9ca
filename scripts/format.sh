#!/usr/bin/env bash
# Formats the C++ sources with clang-format (.clang-format at the top), or with --check lists the
# files that differ from it and exits 1. docs/ is left as written: docs/tour.md shows its programs
# byte for byte (tests/docs/tour_test.cpp).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format > /dev/null || { echo "format.sh: needs clang-format (apt install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files -- 'autodiff/*.[ch]pp' 'nn/*.[ch]pp' 'wae/*.[ch]pp' 'apps/*.[ch]pp' 'tests/*.[ch]pp' \
                                     'bench/*.[ch]pp')
if [[ ${1:-} == --check ]]; then
  clang-format --dry-run -Werror "${files[@]}" 2> /tmp/format-check.$$ || {
    grep -o '^[^:]*:[0-9]*:[0-9]*: error' /tmp/format-check.$$ | cut -d: -f1 | sort -u | sed 's/^/not formatted: /' >&2
    rm -f /tmp/format-check.$$
    echo "run scripts/format.sh" >&2
    exit 1
  }
  rm -f /tmp/format-check.$$
else
  clang-format -i "${files[@]}"
fi
