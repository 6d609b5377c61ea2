# blocks(), describe(), plugins(): the same catalog as the command's, as Python data.
import pytest
import sensorflow as sf


def test_blocks_lists_every_type_with_its_line(run_cli):
    listed = sf.blocks()
    assert "butterworth" in listed and "pseudo_model_ekf" in listed
    assert "array_input" in listed and "array_output" in listed
    cli = run_cli("blocks").stdout
    for block_type in ("butterworth", "csv_source", "allan", "mekf_attitude"):
        assert block_type in cli and block_type in listed
    assert all(doc and "\n" not in doc for doc in listed.values())


def test_describe_gives_ports_parameters_limits_and_defaults():
    d = sf.describe("butterworth")
    assert d["type"] == "butterworth" and d["kind"] == "transform"
    assert [p["name"] for p in d["inputs"]] == ["in"]
    params = {p["name"]: p for p in d["parameters"]}
    assert params["order"]["type"] == "int" and params["order"]["default"] == 4
    assert params["order"]["min"] == 1 and params["order"]["max"] == 8
    assert params["cutoff_hz"]["unit"] == "Hz"
    assert "lowpass" in params["band"]["choices"]
    assert params["on_missing"]["default"] == d["missing"]["policy"]
    assert d["missing"]["doc"]
    assert d["plugin"].endswith(".so")


def test_describe_unknown_type_suggests_the_nearest():
    with pytest.raises(KeyError, match="did you mean 'butterworth'"):
        sf.describe("butterwort")


def test_plugins_are_loaded_with_their_blocks():
    p = sf.plugins()
    assert not p["failed"] and not p["conflicts"]
    names = {plugin["name"] for plugin in p["loaded"]}
    assert {"prefilters", "estimators", "sources"} <= names
    every = [b for plugin in p["loaded"] for b in plugin["blocks"]]
    assert "butterworth" in every
