"""The layers of ARCHITECTURE.md: sslenv imports nothing above it (and needs no torch/SB3)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ["sslenv", "playbook_agent", "learners", "experiments"]


def _imports(package: str) -> set[str]:
    found: set[str] = set()
    for path in (ROOT / package).rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                found.add(node.module.split(".")[0])
    return found


def test_each_layer_imports_only_layers_below_it():
    for i, layer in enumerate(LAYERS):
        above = set(LAYERS[i + 1 :])
        bad = _imports(layer) & above
        assert not bad, f"{layer} imports {sorted(bad)}, which sit above it"


def test_sslenv_imports_no_learning_frameworks():
    assert not _imports("sslenv") & {"torch", "stable_baselines3", "ray"}


def test_sslenv_imports_without_torch_or_pygame_loaded():
    code = (
        "import sys, sslenv, sslenv.ssl_soccer_v0, sslenv.wrappers, sslenv.policies; "
        "bad = [m for m in ('torch', 'stable_baselines3', 'pygame', 'playbook_agent', 'experiments') "
        "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr
