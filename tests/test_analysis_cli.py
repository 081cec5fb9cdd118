"""zfl-analysis surface and describe."""
import json

from zfl_analysis.cli import main


def test_surface_command(tmp_path, capsys):
    out = tmp_path / "surface.png"
    assert main(["surface", "--controller", "zfl", "--vs", "fl1", "--output",
                 "omega", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert out.stat().st_size > 10_000
    assert "Control-surface features of zfl" in text
    assert "Control-surface features of fl1" in text
    assert "period-2 chatter possible" in text and "difference zfl - fl1" in text


def test_surface_json(capsys):
    assert main(["surface", "--controller", "fl1", "--output", "v",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["features"][0]["name"] == "fl1"


def test_describe_command(tmp_path, capsys):
    out = tmp_path / "df.png"
    assert main(["describe", "--controller", "zfl", "--h", "1.0", "--D",
                 "0.6", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert out.stat().st_size > 10_000
    # the saturated spin: a neutral period-2 orbit (flat slice)
    assert "sampled describing function [crest]: neutral cycle" in text
    assert "(for reference) describing function: stable cycle" in text
    assert "simulated: periodic cycle" in text and "agrees" in text


def test_describe_json(capsys):
    assert main(["describe", "--controller", "fl1", "--h", "0.05", "--D",
                 "0.6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (case,) = data["cases"]
    assert case["predicted"] == [] and case["agrees"] is True
    assert data["method"] == "sampled"


def test_describe_json_one_sample_delay_and_classical_method(capsys):
    args = ["describe", "--controller", "fl1", "--h", "0.05", "--D", "0.6",
            "--delay", "1", "--json"]
    assert main(args) == 0
    (case,) = json.loads(capsys.readouterr().out)["cases"]
    assert sorted(c["pattern"] for c in case["predicted"]) == ["crest",
                                                              "straddle"]
    for c in case["predicted"]:
        orbit = c["exact_orbit"]
        assert len(orbit["samples"]) == 6 and orbit["stability"] == "stable"
    assert case["agrees"] is True and len(case["classical"]) == 1
    assert main(args + ["--method", "continuous"]) == 0
    (case,) = json.loads(capsys.readouterr().out)["cases"]
    assert case["agrees"] is False and case["classical"] is None


def test_analysis_commands_refuse_bad_input(capsys):
    assert main(["describe", "--controller", "kanayama"]) == 2
    assert "no static fuzzy map" in capsys.readouterr().err
    assert main(["surface", "--controller", "nope"]) == 2
    assert "unknown fuzzy map" in capsys.readouterr().err
    assert main(["describe", "--h", "0"]) == 2
    assert main(["describe", "--D", "a,b"]) == 2
    assert main(["surface", "--phi-max", "500"]) == 2
    assert main(["surface", "--rule-base", "/nonexistent.toml"]) == 2
