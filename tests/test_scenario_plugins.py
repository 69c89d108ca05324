"""Plug-in methods named by a scenario (``scenario.plugins``, ``riverice run --plugin``)."""

import textwrap
from pathlib import Path

import pytest
from _riverice_toy import TINY_SCENARIO

from riverice.cli import main
from riverice.scenario import ScenarioError, load_scenario
from riverice.scenario.errors import ScenarioFileNotFoundError


def write_plugin(folder: Path, stem: str, law: str) -> Path:
    """A plug-in file registering a law (the viscous-plastic law under another name)."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}.py"
    path.write_text(textwrap.dedent(f"""
        from riverice.laws import LAWS
        from riverice.laws.viscous_plastic import ViscousPlasticLaw


        @LAWS.register("{law}")
        class PluginLaw(ViscousPlasticLaw):
            marker = "{stem}"
    """))
    return path


def write_scenario(folder: Path, law: str, plugins: str = "") -> Path:
    """The tiny scenario with ``methods.law = law`` and ``plugins`` in its [scenario]."""
    path = folder / "scenario.toml"
    text = TINY_SCENARIO.replace('name = "tiny"\n', f'name = "tiny"\n{plugins}\n', 1)
    path.write_text(text.replace("[methods]\n", f'[methods]\nlaw = "{law}"\n', 1))
    return path


def test_a_scenario_names_a_plugin_file_relative_to_itself(tmp_path, monkeypatch):
    write_plugin(tmp_path / "scen", "plug_rel", "plugin-rel-law")
    path = write_scenario(tmp_path / "scen", "plugin-rel-law", 'plugins = ["plug_rel.py"]')
    monkeypatch.chdir(tmp_path)  # not the scenario's folder
    scenario = load_scenario(path)
    assert scenario["methods"]["law"] == "plugin-rel-law"
    assert scenario["scenario"]["plugins"] == [str((tmp_path / "scen" / "plug_rel.py").resolve())]
    again = load_scenario(scenario.write(tmp_path / "resolved.toml"))  # the record re-loads
    assert again.data == scenario.data


def test_without_the_plugin_the_method_is_unknown(tmp_path):
    write_plugin(tmp_path, "plug_unused", "plugin-unused-law")
    with pytest.raises(ScenarioError, match="methods.law"):
        load_scenario(write_scenario(tmp_path, "plugin-never-registered"))


def test_a_set_override_and_the_plugins_argument_are_relative_to_here(tmp_path, monkeypatch):
    write_plugin(tmp_path / "here", "plug_set", "plugin-set-law")
    write_plugin(tmp_path / "here", "plug_arg", "plugin-arg-law")
    monkeypatch.chdir(tmp_path / "here")
    scenario = load_scenario("default", ['scenario.plugins=["plug_set.py"]',
                                         "methods.law=plugin-set-law"])
    assert scenario["scenario"]["plugins"] == [str(tmp_path / "here" / "plug_set.py")]
    both = load_scenario("default", ['scenario.plugins=["plug_set.py"]'],
                         plugins=["plug_arg.py", "plug_set.py"])  # appended, once each
    assert both["scenario"]["plugins"] == [str(tmp_path / "here" / n)
                                           for n in ("plug_set.py", "plug_arg.py")]


def test_a_plugin_module_by_name(tmp_path, monkeypatch):
    folder = tmp_path / "site"
    write_plugin(folder / "mylab_plugins", "__init__", "plugin-module-law")
    monkeypatch.syspath_prepend(str(folder))
    scenario = load_scenario("default", ["methods.law=plugin-module-law"],
                             plugins=["mylab_plugins"])
    assert scenario["scenario"]["plugins"] == ["mylab_plugins"]


@pytest.mark.parametrize("entry, error, words", [
    ("missing.py", ScenarioFileNotFoundError, "plug-in file 'missing.py' not found"),
    ("data/notes.txt", ScenarioError, "is not a .py file"),
    ("not a module", ScenarioError, "neither a .py file nor a module name"),
    ("riverice_no_such_module_xyz", ScenarioError, "no module named "
     "'riverice_no_such_module_xyz' is installed"),
])
def test_a_plugin_that_cannot_be_found_is_named(tmp_path, entry, error, words):
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "notes.txt").write_text("")
    with pytest.raises(error, match="scenario.plugins") as caught:
        load_scenario(write_scenario(tmp_path, "viscous-plastic", f"plugins = [{entry!r}]"))
    assert words in str(caught.value)


def test_a_plugin_that_fails_on_import_names_its_file_and_line(tmp_path):
    (tmp_path / "plug_raises.py").write_text("x = 1\nraise RuntimeError('no licence')\n")
    (tmp_path / "plug_syntax.py").write_text("x = (\n")
    with pytest.raises(ScenarioError, match=r"RuntimeError: no licence \(.*plug_raises.py, "
                                            r"line 2\)"):
        load_scenario("default", plugins=[str(tmp_path / "plug_raises.py")])
    with pytest.raises(ScenarioError, match=r"SyntaxError: .*plug_syntax.py, line 1\)"):
        load_scenario("default", plugins=[str(tmp_path / "plug_syntax.py")])
    import sys

    assert "riverice_plugin_plug_raises" not in sys.modules  # a failed import leaves nothing


def test_two_plugin_files_of_one_name_are_refused(tmp_path):
    first = write_plugin(tmp_path / "a", "plug_twice", "plugin-twice-a")
    second = write_plugin(tmp_path / "b", "plug_twice", "plugin-twice-b")
    load_scenario("default", plugins=[str(first)])
    load_scenario("default", plugins=[str(first)])  # the same file again: already imported
    with pytest.raises(ScenarioError, match="rename one of the two files"):
        load_scenario("default", plugins=[str(second)])


def test_list_shows_a_plugins_methods(tmp_path, monkeypatch, capsys):
    write_plugin(tmp_path, "plug_list", "plugin-list-law")
    monkeypatch.chdir(tmp_path)
    assert main(["list", "--plugin", "plug_list.py"]) == 0
    assert "plugin-list-law" in capsys.readouterr().out
    assert main(["list", "--plugin", "plug_none.py"]) == 1
    assert "--plugin: plug-in file 'plug_none.py' not found" in capsys.readouterr().err


def test_run_and_resume_a_scenario_with_a_plugin_law(tmp_path, monkeypatch, capsys):
    """The checkpoint pickles the plug-in's law; resume imports it from the record first."""
    import pickle
    import re
    import sys

    write_plugin(tmp_path / "mine", "plug_run", "plugin-run-law")
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "run"
    assert main(["run", "default", "--plugin", "mine/plug_run.py", "--set",
                 "methods.law=plugin-run-law", "--set", "time.end=20", "--set",
                 "time.checkpoint_interval=10", "--out", str(out), "--no-progress",
                 "--no-figures"]) == 0
    checkpoint = sorted((out / "checkpoints").glob("checkpoint_*.pkl"))[-1]
    assert b"riverice_plugin_plug_run" in checkpoint.read_bytes()
    law = pickle.loads(checkpoint.read_bytes())["simulation"].law
    assert type(law).marker == "plug_run"
    assert main(["resume", str(out), "--end", "30", "--no-progress", "--no-figures"]) == 0
    capsys.readouterr()
    # without the record of its plug-in, the checkpoint says which module it needs
    text = (out / "scenario.toml").read_text()
    (out / "scenario.toml").write_text(re.sub(r"(?m)^plugins = .*$", "plugins = []", text))

    del sys.modules["riverice_plugin_plug_run"]
    assert main(["resume", str(out), "--end", "40", "--no-progress", "--no-figures"]) == 1
    err = capsys.readouterr().err
    assert "needs the module 'riverice_plugin_plug_run'" in err
    assert "scenario.plugins" in err


def test_a_plugin_file_imported_from_two_threads_at_once_registers_before_either_looks(
        tmp_path):
    import threading

    (tmp_path / "plug_slow.py").write_text(textwrap.dedent("""
        import time
        from riverice.laws import LAWS
        from riverice.laws.viscous_plastic import ViscousPlasticLaw
        time.sleep(0.5)


        @LAWS.register("plugin-slow-law")
        class SlowLaw(ViscousPlasticLaw):
            pass
    """))
    path = write_scenario(tmp_path, "plugin-slow-law", 'plugins = ["plug_slow.py"]')
    outcomes = []

    def load():
        try:
            load_scenario(path)
            outcomes.append("ok")
        except ScenarioError as exc:
            outcomes.append(str(exc))

    threads = [threading.Thread(target=load) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert outcomes == ["ok", "ok"]


def test_a_run_plugin_that_is_missing_is_named_as_the_option(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "default", "--plugin", "nonexist.py", "--out", "x"]) == 1
    assert "--plugin: plug-in file 'nonexist.py' not found" in capsys.readouterr().err
