"""The shipped protocols, trajectories and rig files are found in a checkout and inside a wheel."""

from __future__ import annotations

from pathlib import Path

import pytest

import app.shipped as shipped

ROOT = Path(__file__).resolve().parents[1]


def test_a_checkout_finds_the_folders_beside_the_package() -> None:
    for name in shipped.SHIPPED:
        assert shipped.shipped_dir(name) == ROOT / name
        assert any(shipped.shipped_dir(name).iterdir())


def test_a_wheel_finds_its_packaged_copies_first(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    package = tmp_path / "site-packages" / "app"
    (package / "_shipped" / "protocols").mkdir(parents=True)
    (package / "_shipped" / "protocols" / "demo.yaml").write_text("name: demo\n")
    monkeypatch.setattr(shipped, "_PACKAGE", package)
    assert shipped.shipped_dir("protocols") == package / "_shipped" / "protocols"
    assert shipped.shipped_dir("rigs") == package.parent / "rigs"  # not packaged: beside it, as in a checkout
    with pytest.raises(ValueError, match="use one of"):
        shipped.shipped_dir("secrets")
