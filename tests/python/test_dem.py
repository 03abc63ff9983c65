# The DEM through Python: a compaction that its callback stops, and one whose callback raises.
import multiprocessing

import numpy as np
import pytest

import densa
from conftest import LEAD

# A small walled packing and a fast strain rate: a few seconds per run.
RUN = dict(LEAD, law="storakers", path="isostatic", rho_max=0.68, strain_per_step=2e-5, output_drho=0.01)


@pytest.fixture(scope="module")
def packing():
    p = densa.pack(count=16, radius_mm=0.15, box_mm=(0.8, 0.8, 0.8), seed=3)
    assert p["centres"].shape == (16, 3) and p["radii"].shape == (16,)
    assert p["periodic"] == (False, False, False)
    assert 0.4 < p["density"] < 0.5
    return p


@pytest.fixture(scope="module")
def full_run(packing):
    return densa.compact(packing, **RUN)


def test_the_callback_stops_the_run(packing, full_run):
    seen = []

    def stop_above_06(point):
        seen.append(point)
        return point["rho"] <= 0.6  # False stops

    c = densa.compact(packing, callback=stop_above_06, **RUN)
    rho = c["rho"]
    assert rho[-1] > 0.6 and np.all(rho[:-1] <= 0.6)  # ends at the first point above 0.6
    assert len(c) < len(full_run) and full_run["rho"][-1] >= 0.68
    assert full_run.find_meta("result") == "reached rho_max"
    assert c.find_meta("result") == f"stopped: stopped by the point callback at density {rho[-1]:.4f}"
    # The callback saw every point of the returned curve, with its columns, and nothing after.
    assert len(seen) == len(c)
    assert list(seen[0]) == c.names
    assert [p["rho"] for p in seen] == list(rho)
    # Stopping changes no number: the stopped curve is the full run's beginning, bit for bit.
    for name in c.names:
        np.testing.assert_array_equal(c[name], full_run[name][: len(c)], err_msg=name)


def test_true_or_none_from_the_callback_continues(packing, full_run):
    c = densa.compact(packing, callback=lambda p: None, **RUN)
    np.testing.assert_array_equal(c["szz_MPa"], full_run["szz_MPa"])


def test_an_exception_in_the_callback_stops_the_run_and_propagates(packing):
    calls = []

    def boom(point):
        calls.append(point["rho"])
        if point["rho"] > 0.55:
            raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        densa.compact(packing, callback=boom, **RUN)
    assert calls[-1] > 0.55 and all(r <= 0.55 for r in calls[:-1])  # stopped at once


def test_voronoi_cells_fill_the_box(packing):
    cells = densa.voronoi(packing)
    v = cells["cell_volume_m3"]
    assert len(v) == 16 and np.all(v > 0)
    box = np.prod(packing["hi"] - packing["lo"])
    assert abs(v.sum() / box - 1) < 1e-9  # the cells tile the box (walls: mirror images)
    np.testing.assert_allclose(cells["rho_local"], 4 / 3 * np.pi * packing["radii"] ** 3 / v, rtol=1e-12)


def test_packing_dict_and_file_round_trip(packing, tmp_path):
    f = tmp_path / "p.txt"
    densa.write_packing(f, packing)
    back = densa.read_packing(f)
    np.testing.assert_array_equal(back["centres"], packing["centres"])
    np.testing.assert_array_equal(back["radii"], packing["radii"])
    np.testing.assert_array_equal(back["lo"], packing["lo"])
    np.testing.assert_array_equal(back["hi"], packing["hi"])


def _stresses(packing, run):
    c = densa.compact(packing, **run)
    return [list(c["rho"]), list(c["szz_MPa"])]


def test_a_forked_child_compacts_on_two_threads_as_its_parent():
    # The engine's threads are a team per calling thread. A child of fork has only the thread
    # that forked (a multiprocessing pool started by fork, say): its team must start workers of
    # its own rather than wait for the parent's, and then give the parent's bits (the same
    # inputs and thread count).
    p = densa.pack(count=1500, radius_mm=0.15, density=0.55, periodic=True, seed=5)
    run = dict(LEAD, law="hertz", path="isostatic", rho_max=0.64, strain_per_step=2e-5,
               output_drho=0.01, threads=2)
    parent = _stresses(p, run)  # the parent's team now has its worker
    assert len(parent[0]) >= 8 and max(parent[1]) > 0
    with multiprocessing.get_context("fork").Pool(1) as pool:
        child = pool.apply_async(_stresses, (p, run)).get(timeout=120)
    assert child == parent
