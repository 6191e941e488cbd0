#!/usr/bin/env bash
# Python clients for the VTK output tests (meshio, pyvista, imageio) and the Python API's build
# and tests (maturin, pytest, pandas, tqdm, matplotlib: python/, issue 25), fronts (the Richards
# similarity reference, issue 24: tools/reference/richards_similarity.py), in a cached virtual
# environment under target/ (ignored by git). Idempotent: an existing, working venv is reused.
# Usage: bash .ci/py-clients.sh [VENV_DIR]   (default: $BMAC_PY_CLIENTS, else target/py-clients)
# tests/it/vtk_clients.rs and tests/cli/run_animation.rs run tests/clients/check_vtk.py with this venv
# when it exists (they look in the same place: $BMAC_PY_CLIENTS, else target/py-clients).
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${1:-${BMAC_PY_CLIENTS:-target/py-clients}}"
stamp="$venv/.bmac-clients-ok"
packages=(meshio pyvista imageio maturin pytest pandas tqdm matplotlib fronts)
if [ -f "$stamp" ] && "$venv/bin/python" -c "import meshio, pyvista, imageio, pytest, pandas, tqdm, matplotlib, fronts" 2>/dev/null && [ -x "$venv/bin/maturin" ]; then
    echo "py-clients: reusing $venv"
    exit 0
fi
rm -rf "$venv"
mkdir -p "$(dirname "$venv")"
python3 -m venv "$venv"
"$venv/bin/pip" install --quiet --disable-pip-version-check --upgrade pip
"$venv/bin/pip" install --quiet --disable-pip-version-check "${packages[@]}"
"$venv/bin/python" -c "import meshio, pyvista, imageio, vtk; print('py-clients: meshio', meshio.__version__, 'pyvista', pyvista.__version__, 'vtk', vtk.vtkVersion.GetVTKVersion(), 'imageio', imageio.__version__)"
touch "$stamp"
