#!/usr/bin/env bash
# cmake --install puts the command and the whole package into a prefix: every module of the
# installed package imports from there (doing no work: nothing printed), none from the build.
# Arguments: scratch prefix, build dir, package dir under the prefix.
set -euo pipefail
prefix=$1 build=$2 pkgdir=$3
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" > /dev/null
test -x "$prefix/bin/granshear" || { echo "no $prefix/bin/granshear"; exit 1; }
cd /
out=$(env -u PYTHONPATH PYTHONPATH="$prefix/$pkgdir" /usr/bin/python3 - "$prefix" <<'PY'
import importlib
import pkgutil
import sys

import granshear

names = ["granshear"] + [
    m.name
    for m in pkgutil.walk_packages(granshear.__path__, "granshear.")
    if not m.name.endswith("__main__")  # the command, run by python3 -m granshear
]
for name in names:
    mod = importlib.import_module(name)
    assert mod.__file__.startswith(sys.argv[1]), f"{name} imported from {mod.__file__}"
print(len(names), "modules")
PY
)
case "$out" in
  *" modules") echo "imported from $prefix: $out" ;;
  *) echo "importing the installed package printed: $out"; exit 1 ;;
esac
