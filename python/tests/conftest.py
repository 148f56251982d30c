"""Fixtures of the package's tests: the workspace root (for its committed
run folders) and the reference values of the Rust crates, which
`tests/python_package.rs` computes and passes in `NONCOAX_RUST_REFERENCE`."""

import json
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def reference():
    path = os.environ.get("NONCOAX_RUST_REFERENCE")
    if not path:
        pytest.skip("NONCOAX_RUST_REFERENCE is not set: run these through `cargo test --release --test noncoax python_package`")
    return json.loads(Path(path).read_text())


@pytest.fixture(scope="session")
def paper_run():
    import noncoax

    return noncoax.read_run(ROOT / "data" / "results" / "paper")
