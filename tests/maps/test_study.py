"""The stability-map study and the report's "beyond the paper" section, on the stand-in."""

from __future__ import annotations

import pytest

from uqdrill.report._beyond import beyond_blocks, run_beyond
from uqdrill.studies.stability_map import main


@pytest.mark.slow
def test_study_writes_the_maps(tmp_path, standin_db, hyper_file, monkeypatch):
    res = main(tmp_path / "s", standin_db, small=True)
    assert res["available"]
    assert [r["variance_factor"] for r in res["variance_sensitivity"]] == [0.25, 1.0, 4.0]
    for fig in res["figures"]:
        assert (tmp_path / "s" / fig).stat().st_size > 10_000
    assert (tmp_path / "s" / "stability_map.npz").exists()
    # the wider the law, the larger its probability outside the safe corner's cells
    shares = [r["share_p_sustained_le_risk"] for r in res["variance_sensitivity"]]
    assert shares[0] >= shares[-1]
    b = res["paper_law"]["deterministic_boundary_rpm_at_wob"]
    assert any(v is not None for v in b.values())


@pytest.mark.slow
def test_beyond_section_blocks(tmp_path, standin_db, hyper_file):
    res = run_beyond(tmp_path, standin_db, small=True)
    blocks = beyond_blocks(res)
    assert blocks[0] == ("h2", "Beyond the paper: stochastic stability map")
    kinds = [b[0] for b in blocks]
    assert kinds.count("figure") == 2 and "table" in kinds
    assert (tmp_path / "stability_map.png").exists()
    missing = beyond_blocks({"available": False, "message": "no envelope database at x"})
    assert "Not available" in missing[1][1]
