"""Run a scenario from Python: the same run as ``riverice run``, with its outputs."""

import tempfile

from riverice.scenario import load_scenario
from riverice.scenario.runner import run_scenario

# a built-in name or a TOML file, and --set style overrides
scenario = load_scenario("default", ["time.end=300", "output.figures=false"])
folder = tempfile.mkdtemp(prefix="riverice-")  # or any folder of yours
result = run_scenario(scenario, folder, progress=False)
sim = result.simulation  # the Simulation in its final state
print(f"{result.steps} steps to t = {result.time:g} s; {sim.parcels.n} parcels, "
      f"max thickness {sim.parcels.thickness.max():.3f} m; outputs in {result.folder}")
