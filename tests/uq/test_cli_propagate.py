"""``uqdrill propagate`` on the synthetic demo sweep."""

from __future__ import annotations

import json

from uqdrill.cli import main


def test_cli_propagate_synthetic(capsys, tmp_path):
    png = tmp_path / "out.png"
    code = main(
        [
            "propagate",
            "--synthetic",
            "120",
            "--dist",
            "gamma",
            "--qoi",
            "bit_speed",
            "--plot",
            str(png),
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["unit"] == "rad/s" and out["rpm"]["unit"] == "rpm"
    assert png.stat().st_size > 0


def test_cli_propagate_stick_duration(capsys):
    assert (
        main(
            [
                "propagate",
                "--synthetic",
                "80",
                "--qoi",
                "stick_duration",
                "--method",
                "pce_piecewise",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    assert out["atoms"][0]["label"] == "no stick phase"
