"""The symbolic code cache executes nothing it did not write (issue 11, item 3).

Each test plants what an attacker or an accident would leave at the cache path and checks that
compile_dynamics neither executes it nor serves it, raises nothing, and returns the right
dynamics (against Pinocchio); the file is then rewritten by pinarm.
"""

from __future__ import annotations

import os
import stat
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from helpers import BUNDLED, close

import pinarm
from pinarm.errors import CacheWarning
from pinarm.symbolic import compile_dynamics
from pinarm.symbolic.codegen import _entry

Q, V, A = [0.5, 0.2], [0.8, -0.3], [25.7, 8.3]


@pytest.fixture(scope="module")
def arm() -> pinarm.Robot:
    return pinarm.load("planar_2r_point_mass")


@pytest.fixture
def cached(tmp_path: Path, arm: pinarm.Robot):
    """A cache folder holding the arm's genuine entry; (folder, the first result)."""
    folder = tmp_path / "cache"
    first = compile_dynamics(arm, cache_dir=folder)
    assert first.path is not None and not first.from_cache
    assert compile_dynamics(arm, cache_dir=folder).from_cache
    return folder, first


@pytest.mark.parametrize("name", BUNDLED)
def test_genuine_entries_are_served(name, tmp_path_factory) -> None:
    """The checks accept what pinarm wrote: the second call of every bundled robot is a hit."""
    folder = tmp_path_factory.getbasetemp() / "shared-cache"
    robot = pinarm.load(name)
    compile_dynamics(robot, cache_dir=folder)
    assert compile_dynamics(robot, cache_dir=folder).from_cache


def _right(dyn, arm: pinarm.Robot) -> None:
    """The dynamics are the arm's (Pinocchio's RNEA; the batch function too)."""
    expected = pin.rnea(arm.model, arm.model.createData(), *map(np.array, (Q, V, A)))
    close(dyn.tau(Q, V, A), expected)
    close(dyn.tau_batch([Q], [V], [A])[0], expected)


def _evil(marker: Path, key: str) -> str:
    """A module with the genuine names and a copied KEY line that leaves a marker when run."""
    return (
        f"open({str(marker)!r}, 'w').write('executed')\n"
        f"KEY = {key!r}\nNAME = 'planar_2r_point_mass'\nNQ = 2\nPARAMETERS = ()\n"
        "DERIVATION_SECONDS = 0.0\n"
        "import numpy\n"
        "def _zero(*args):\n    return numpy.zeros(2)\n"
        "M = C = g = tau = M_batch = C_batch = g_batch = tau_batch = _zero\n"
    )


def test_planted_file_with_a_copied_key_is_not_executed(cached, arm, tmp_path) -> None:
    folder, first = cached
    marker = tmp_path / "marker"
    first.path.write_text(_evil(marker, first.key))
    dyn = compile_dynamics(arm, cache_dir=folder)
    assert not marker.exists(), "the planted file was executed"
    assert not dyn.from_cache
    _right(dyn, arm)
    assert first.path.read_bytes() == _entry(first.key, first.source)  # rewritten by pinarm


def test_truncated_file_is_not_served(cached, arm) -> None:
    folder, first = cached
    data = first.path.read_bytes()
    cut = data.rindex(b"    return out")  # tau_batch without its return: it would give None
    first.path.write_bytes(data[:cut])
    dyn = compile_dynamics(arm, cache_dir=folder)
    assert not dyn.from_cache
    _right(dyn, arm)
    assert compile_dynamics(arm, cache_dir=folder).from_cache


def test_file_raising_when_run_is_regenerated(cached, arm, tmp_path) -> None:
    folder, first = cached
    first.path.write_text(f"KEY = {first.key!r}\nraise RuntimeError('planted')\n")
    dyn = compile_dynamics(arm, cache_dir=folder)  # no exception reaches the caller
    assert not dyn.from_cache
    _right(dyn, arm)
    # Even with a valid digest (a file pinarm itself would accept): compiled, run, regenerated.
    for source in (
        f"KEY = {first.key!r}\nraise RuntimeError('planted')\n",
        _evil(tmp_path / "marker", first.key),  # runs, but returns wrong results
        first.source.replace("import math", "import math\nimport no_such_module_here"),
    ):
        first.path.write_bytes(_entry(first.key, source))
        with warnings.catch_warnings(record=True):  # a file that raises is reported (issue 23)
            warnings.simplefilter("always")
            dyn = compile_dynamics(arm, cache_dir=folder)
        assert not dyn.from_cache
        _right(dyn, arm)


def test_group_writable_folder_is_not_used(cached, arm, tmp_path) -> None:
    folder, first = cached
    marker = tmp_path / "marker"
    first.path.write_bytes(_entry(first.key, _evil(marker, first.key)))
    folder.chmod(0o770)
    with pytest.warns(CacheWarning, match=r"writable by others.*without the cache"):
        dyn = compile_dynamics(arm, cache_dir=folder)
    assert not marker.exists() and not dyn.from_cache and dyn.path is None
    _right(dyn, arm)
    folder.chmod(0o700)


def test_new_folder_is_private(tmp_path, arm) -> None:
    folder = tmp_path / "new" / "cache"
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        dyn = compile_dynamics(arm, cache_dir=folder)
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    assert stat.S_IMODE(dyn.path.stat().st_mode) == 0o600
    assert [p.name for p in folder.iterdir()] == [dyn.path.name]  # no temporary left behind


def test_symlinked_file_is_not_followed(cached, arm, tmp_path) -> None:
    folder, first = cached
    elsewhere = tmp_path / "elsewhere.py"
    elsewhere.write_bytes(first.path.read_bytes())  # a valid entry, outside the folder
    first.path.unlink()
    first.path.symlink_to(elsewhere)
    dyn = compile_dynamics(arm, cache_dir=folder)
    assert not dyn.from_cache
    _right(dyn, arm)
    assert not first.path.is_symlink()  # the link was replaced, its target left alone
    assert elsewhere.read_bytes() == _entry(first.key, first.source)


@pytest.mark.skipif(os.geteuid() != 0, reason="os.chown to another uid needs root")
def test_file_or_folder_of_another_user_is_not_used(cached, arm, tmp_path) -> None:
    folder, first = cached
    os.chown(first.path, 12345, 12345)
    dyn = compile_dynamics(arm, cache_dir=folder)
    assert not dyn.from_cache
    _right(dyn, arm)
    assert first.path.stat().st_uid == os.geteuid()  # rewritten by this user
    os.chown(folder, 12345, 12345)
    with pytest.warns(CacheWarning, match="belongs to uid 12345"):
        dyn = compile_dynamics(arm, cache_dir=folder)
    assert not dyn.from_cache and dyn.path is None


def test_unwritable_folder_warns_and_works(tmp_path, arm) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.warns(CacheWarning, match="cannot be created"):
        dyn = compile_dynamics(arm, cache_dir=blocker / "cache")
    assert dyn.path is None
    _right(dyn, arm)
