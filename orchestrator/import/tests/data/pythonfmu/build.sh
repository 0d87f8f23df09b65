#!/usr/bin/env bash
# Builds the pythonfmu test FMUs of the importer tests.
#
# Usage: build.sh VENV_PYTHON OUTDIR
#   VENV_PYTHON  the python of a venv with pythonfmu installed, e.g.
#                python3 -m venv /tmp/pyfmu && /tmp/pyfmu/bin/pip install pythonfmu==0.7.0
#   OUTDIR       where to write the .fmu files (created if needed)
#
# Then run the tests with ORCHESTRATOR_TEST_PYTHONFMU_DIR=OUTDIR.
#
# Besides the FMUs, OUTDIR receives `libpython.txt`: the path of the shared libpython of
# VENV_PYTHON. A pythonfmu binary calls the Python C API but does not link libpython (its usual
# host, FMPy, is a Python process that already has it), so a Rust host must load that library
# with its symbols global before loading the FMU; the tests do so with
# `importer::preload_global_library` (the alternative is LD_PRELOAD). The embedded interpreter
# then finds its standard library from the prefix compiled into libpython; `pythonhome.txt`
# records `sys.base_prefix` for hosts that must set PYTHONHOME (a relocated Python).
set -euo pipefail

if [ "$#" -ne 2 ]; then
    echo "usage: $0 VENV_PYTHON OUTDIR" >&2
    exit 2
fi
python="$1"
out="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

mkdir -p "$out"
out="$(cd "$out" && pwd)"

# ImporterProbe: Real/Integer/Boolean/String, parameters, discrete outputs, FMU state.
"$python" -m pythonfmu build -f "$here/ImporterProbe.py" -d "$out" --handle-state --serialize-state

"$python" - "$out" <<'PY'
import os
import sys
import sysconfig

out = sys.argv[1]
if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
    sys.exit(f"{sys.executable} is not built with a shared libpython: a pythonfmu FMU cannot be "
             "hosted outside Python with it (use a Python built with --enable-shared)")
names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
dirs = [sysconfig.get_config_var(k) for k in ("LIBDIR", "LIBPL")]
candidates = [os.path.join(d, n) for d in dirs if d for n in names if n]
found = next((c for c in candidates if os.path.isfile(c)), None)
if found is None:
    sys.exit(f"no shared libpython found among {candidates}")
with open(os.path.join(out, "libpython.txt"), "w") as f:
    f.write(found + "\n")
with open(os.path.join(out, "pythonhome.txt"), "w") as f:
    f.write(sys.base_prefix + "\n")
print(f"libpython: {found}")
PY
ls -l "$out"
