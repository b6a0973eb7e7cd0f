#!/usr/bin/env bash
# Fails if any C++ file differs from clang-format's output (.clang-format), any Python file from
# black's (lines of 100), or flake8 finds a fault in one (pyflakes' and pycodestyle's checks,
# with black's two exceptions: E203 whitespace before ':' and W503 a break before an operator;
# lines up to 120, since black leaves a long string whole).
# No Python file may edit sys.path: scripts import the granshear package from PYTHONPATH
# (build/python) or an installed prefix. With --fix, fixes what the formatters can.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
mapfile -t py < <(git ls-files '*.py')
black=(black --quiet --line-length 100 --target-version py311)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  "${black[@]}" "${py[@]}"
else
  clang-format --dry-run -Werror "${files[@]}"
  "${black[@]}" --check "${py[@]}"
  flake8 --max-line-length 120 --extend-ignore E203,W503 "${py[@]}"
  if grep -nE 'sys\.path(\.(insert|append|extend)\(| *\+?=)' "${py[@]}"; then
    echo "format: the lines above edit sys.path: import from the granshear package instead" >&2
    exit 1
  fi
  echo "format: ${#files[@]} C++ and ${#py[@]} Python files clean"
fi
