"""Figures and the Markdown report of an identification: every file opened and checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import robot

from pinarm.errors import InputError
from pinarm.identification import Identification, Measurements, identify
from pinarm.identification.report import (
    WrittenReport,
    markdown,
    parameter_figure,
    residual_figure,
    torque_figure,
    write_report,
)

PNG = b"\x89PNG\r\n\x1a\n"
NAMES = (
    "torques.png",
    "residuals.png",
    "parameters.png",
    "validation_torques.png",
    "validation_residuals.png",
)


def _log(seed: int, n: int = 200) -> Measurements:
    """Exact Panda data on random states with torque noise (σ = 0.05 N m), no preprocessing."""
    r = robot("panda_arm")
    rng = np.random.default_rng(seed)
    Q = np.array([r.random_configuration(rng) for _ in range(n)])
    V, A = rng.normal(0, 1.5, (n, 7)), rng.normal(0, 3.0, (n, 7))
    tau = r.rnea(Q, V, A) + 0.05 * rng.standard_normal((n, 7))
    return Measurements(np.arange(n) * 1e-2, Q, tau, V, A, cutoff=None)


@pytest.fixture(scope="module")
def identified() -> tuple[Identification, Measurements, Measurements]:
    data = _log(0)
    return identify(robot("panda_arm"), data, method="ols"), data, _log(1)


@pytest.fixture(scope="module")
def written(identified, tmp_path_factory) -> WrittenReport:
    ident, data, validation = identified
    ident_torque = ident.predict(validation.q, validation.v, validation.a)
    return write_report(
        ident,
        data,
        tmp_path_factory.mktemp("report") / "out",
        validation=validation,
        validation_compare={"again": ident_torque},
    )


def _png(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data.startswith(PNG) and len(data) > 10_000, path
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@pytest.mark.slow
def test_every_file_opened(identified, written: WrittenReport) -> None:
    ident, _, validation = identified
    assert tuple(p.name for p in written.figures) == NAMES
    for path in written.figures:
        width, height = _png(path)
        assert width >= 600 and height >= 400
    text = written.markdown.read_text(encoding="utf-8")
    assert written.markdown.name == "identification.md"
    assert text == markdown(ident, validation=validation)
    table = [line for line in text.splitlines() if line.startswith("| ") and "panda_" in line]
    assert len(table) == 64 + 7 + 7  # base parameters, friction rows, RMS rows
    for name, value, std in zip(
        ident.base_names, ident.base_parameters, ident.std_percent, strict=True
    ):
        assert f"| {name} | {value:.6g} |" in text and f"| {std:.3g} |" in text
    rms = ident.rms(validation)
    assert f"| panda_joint7 [N m] | {ident.residual_rms[6]:.4g} | {rms[6]:.4g} |" in text
    assert f"| panda_joint2 | {ident.friction['panda_joint2']['viscous']:.4g} |" in text


@pytest.mark.slow
def test_figures_show_the_data(identified, written: WrittenReport) -> None:
    ident, data, validation = identified
    saved = {s.path.name: s.figure for s in written.saved}
    for name in ("torques.png", "residuals.png", "validation_torques.png"):
        assert len(saved[name].axes) == 7
        for ax in saved[name].axes:
            assert "[N m]" in ax.get_ylabel()
        assert saved[name].axes[-1].get_xlabel() == "t [s]"
    lines = saved["validation_torques.png"].axes[3].get_lines()
    assert [line.get_label() for line in lines] == ["measured", "identified", "again"]
    assert np.allclose(lines[0].get_ydata(), validation.tau[:, 3])
    assert np.allclose(lines[1].get_ydata(), lines[2].get_ydata())
    predicted = ident.predict(data.q, data.v, data.a)
    shown = saved["residuals.png"].axes[0].get_lines()[0].get_ydata()
    assert np.allclose(shown, data.tau[:, 0] - predicted[:, 0])
    top, bottom = saved["parameters.png"].axes
    heights = [patch.get_height() for patch in top.patches]
    assert np.allclose(heights, ident.std_percent, equal_nan=True)
    assert len(bottom.patches) == 3 * 7  # viscous, Coulomb, offset per joint
    assert "[%]" in top.get_ylabel() and "[N m" in bottom.get_ylabel()


def test_noise_level_in_the_residuals(identified) -> None:
    ident, _, validation = identified
    assert np.allclose(ident.residual_rms, 0.05, rtol=0.3)
    assert np.allclose(ident.rms(validation), 0.05, rtol=0.5)


def test_bad_arguments(identified, tmp_path: Path) -> None:
    ident, data, _ = identified
    with pytest.raises(InputError, match=r"^identification"):
        torque_figure("no", data, tmp_path / "x.png")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"^data"):
        residual_figure(ident, data.q, tmp_path / "x.png")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="compare"):
        torque_figure(ident, data, tmp_path / "x.png", compare={"short": np.zeros((3, 7))})
    with pytest.raises(InputError, match="compare"):
        torque_figure(ident, data, tmp_path / "x.png", compare={"wide": np.zeros((200, 6))})
    many = {str(i): np.zeros((200, 7)) for i in range(7)}
    with pytest.raises(InputError, match="compare"):
        torque_figure(ident, data, tmp_path / "x.png", compare=many)
    with pytest.raises(InputError, match=r"^identification"):
        parameter_figure(None, tmp_path / "x.png")  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"^validation"):
        markdown(ident, validation=data.q)  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"^identification"):
        markdown(None)  # type: ignore[arg-type]
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match=r"^folder"):
        write_report(ident, data, tmp_path / "file" / "sub")
    assert not list(tmp_path.glob("*.png"))
