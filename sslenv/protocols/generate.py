"""Regenerate the Python code of the league protocols from ``sslenv/protocols/proto/*.proto``.

Run ``python -m sslenv.protocols.generate`` (needs the pinned generator of the ``dev`` extra,
``grpcio-tools``). It runs ``python -m grpc_tools.protoc --python_out`` into ``sslenv/protocols/gen/`` (or the
directory given) and rewrites the generated top-level imports of sibling modules (``import x_pb2``) into
package imports (``from sslenv.protocols.gen import x_pb2``), so that the package needs nothing on
``sys.path``. ``tests/test_protocols_generated.py`` regenerates into a temporary directory and compares
byte for byte with the committed files.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
from pathlib import Path

__all__ = ["PROTO_DIR", "GEN_DIR", "GEN_PACKAGE", "proto_files", "generate"]

PROTO_DIR = Path(__file__).resolve().parent / "proto"
GEN_DIR = Path(__file__).resolve().parent / "gen"
GEN_PACKAGE = "sslenv.protocols.gen"

_INIT = '''"""Generated protobuf modules of the league protocols (do not edit; see ``sslenv.protocols.generate``)."""
'''


def proto_files() -> list[Path]:
    """The ``.proto`` files, sorted by name."""
    return sorted(PROTO_DIR.glob("*.proto"))


def _well_known_include() -> str:
    import grpc_tools  # the generator ships google/protobuf/*.proto next to itself

    return str(Path(grpc_tools.__file__).resolve().parent / "_proto")


def _rewrite_imports(text: str, own: set[str]) -> str:
    def repl(match: re.Match[str]) -> str:
        module, alias = match.group(1), match.group(2)
        if module not in own:
            return match.group(0)
        return f"from {GEN_PACKAGE} import {module} as {alias}"

    return re.sub(r"^import (\w+_pb2) as (\w+)$", repl, text, flags=re.MULTILINE)


def generate(out_dir: str | Path = GEN_DIR) -> list[Path]:
    """Generate every module into ``out_dir`` (created if needed) and return the files written.

    Raises:
        RuntimeError: when protoc fails (its message included).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = proto_files()
    cmd = [
        sys.executable,
        "-m",
        "grpc_tools.protoc",
        f"-I{PROTO_DIR}",
        f"-I{_well_known_include()}",
        f"--python_out={out}",
        *[p.name for p in files],
    ]
    result = subprocess.run(cmd, cwd=PROTO_DIR, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"protoc failed ({result.returncode}): {result.stderr.strip()}")
    own = {p.stem + "_pb2" for p in files}
    written = []
    for p in files:
        path = out / f"{p.stem}_pb2.py"
        path.write_text(_rewrite_imports(path.read_text(encoding="utf-8"), own), encoding="utf-8")
        written.append(path)
    init = out / "__init__.py"
    init.write_text(_INIT, encoding="utf-8")
    written.append(init)
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m sslenv.protocols.generate [--out DIR]``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(GEN_DIR), help="output directory (default: sslenv/protocols/gen)")
    args = parser.parse_args(argv)
    for path in generate(args.out):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
