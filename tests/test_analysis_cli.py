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
    assert "describing function: stable cycle" in text
    assert "simulated: periodic cycle" in text and "agrees" in text


def test_describe_json(capsys):
    assert main(["describe", "--controller", "fl1", "--h", "0.05", "--D",
                 "0.6", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    (case,) = data["cases"]
    assert case["predicted"] == [] and case["agrees"] is True


def test_analysis_commands_refuse_bad_input(capsys):
    assert main(["describe", "--controller", "kanayama"]) == 2
    assert "no static fuzzy map" in capsys.readouterr().err
    assert main(["surface", "--controller", "nope"]) == 2
    assert "unknown fuzzy map" in capsys.readouterr().err
    assert main(["describe", "--h", "0"]) == 2
    assert main(["describe", "--D", "a,b"]) == 2
    assert main(["surface", "--phi-max", "500"]) == 2
    assert main(["surface", "--rule-base", "/nonexistent.toml"]) == 2
