"""pytest set-up for the Python side: make scripts/virial_analysis and the helpers here importable."""
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO_ROOT = HERE.parents[1]

for path in (REPO_ROOT / "scripts", HERE):
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))
