"""The committed protobuf code is what the pinned generator makes of the committed .proto files."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

pytest.importorskip("grpc_tools", reason="grpc_tools (the pinned generator, dev extra) is not installed")

from sslenv.protocols import generate  # noqa: E402


def test_regenerated_code_is_byte_identical(tmp_path: Path) -> None:
    written = generate.generate(tmp_path)
    committed = sorted(p.name for p in generate.GEN_DIR.glob("*.py"))
    assert sorted(p.name for p in written) == committed, "a generated module is missing or extra"
    for path in written:
        expected = (generate.GEN_DIR / path.name).read_bytes()
        assert path.read_bytes() == expected, f"{path.name} differs: run python -m sslenv.protocols.generate"


def test_every_proto_has_its_module() -> None:
    protos = {p.stem for p in generate.proto_files()}
    modules = {p.name[: -len("_pb2.py")] for p in generate.GEN_DIR.glob("*_pb2.py")}
    assert protos == modules


def test_generated_code_needs_a_runtime_not_older_than_the_generator() -> None:
    """The runtime bound of the ``hardware`` extra covers the generated code's version check."""
    google = pytest.importorskip("google.protobuf")
    text = (generate.GEN_DIR / "ssl_vision_wrapper_pb2.py").read_text()
    gen_version = tuple(int(v) for v in re.search(r"Protobuf Python Version: (\d+)\.(\d+)\.(\d+)", text).groups())
    runtime = tuple(int(v) for v in google.__version__.split(".")[:3])
    assert runtime >= gen_version
    pyproject = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
    low = re.search(r'"protobuf>=(\d+)\.(\d+)\.(\d+),<(\d+)"', pyproject)
    assert low is not None, "the hardware extra pins protobuf>=X.Y.Z,<N"
    assert tuple(int(v) for v in low.groups()[:3]) >= gen_version
    assert int(low.group(4)) == gen_version[0] + 1
