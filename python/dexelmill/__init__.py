"""dexelmill: milling forces and regenerative chatter in the time domain (dexel model).

The same Scenario, Simulator.update, run and lobes as the command-line program, SI units:

    import dexelmill
    sc = dexelmill.Scenario.load("examples/table2.toml", ["cutting.depth=0.03"])
    r = dexelmill.run(sc)                  # dict of numpy arrays: t, fx, fy, x, ...
    sim = dexelmill.Simulator(sc)          # or step by step:
    out = sim.update(-0.01, 0.0, 600.0, 0.01)

Bad input raises dexelmill.ConfigError (a ValueError) naming the key and the allowed range.
"""
import enum as _enum
import json as _json

import numpy as _np

from ._core import ChatterMonitor, ConfigError, Controller, Cycle, Output, Process, Scenario, Simulator, keys, lobes  # noqa: F401
from ._core import run as _run
from ._core import run_summary as _run_summary
from . import _core

__all__ = ["ConfigError", "Scenario", "Simulator", "Process", "Cycle", "Output", "Result", "Flag", "OUTPUT_FIELDS", "PROCESS_FIELDS", "ChatterMonitor",
           "Controller", "keys", "lobes", "run", "scenario_from_dict", "summary", "study", "Uniform", "Normal"]

# The code's own tables (dexelmill/status.hpp, dexelmill/output_fields.hpp), as Python types.
Result = _enum.IntEnum("Result", {name: code for code, name, _ in _core.result_table()})
Result.__doc__ = "Simulator.update's result: " + "; ".join(f"{n} ({c}): {m}" for c, n, m in _core.result_table())
Flag = _enum.IntFlag("Flag", {name: bit for bit, name, _ in _core.flag_table()})
Flag.__doc__ = "Output.flags bits: " + "; ".join(f"{n} ({b}): {m}" for b, n, m in _core.flag_table())
OUTPUT_FIELDS = tuple(name for name, _, _ in _core.output_fields())
OUTPUT_UNITS = {name: unit for name, unit, _ in _core.output_fields()}
# What the process loop adds (Process.update's Cycle attributes): the monitor's and the controller's.
PROCESS_FIELDS = tuple(name for name, _, _ in _core.process_fields())
PROCESS_UNITS = {name: unit for name, unit, _ in _core.process_fields()}
Output.result = property(lambda self: Result(self.result_code), doc="the cycle's dexelmill.Result")


def _output_dict(self):
    """The Output as a dict of its fields (and chip, result)."""
    d = {f: getattr(self, f) for f in OUTPUT_FIELDS}
    d["chip"] = self.chip
    d["result"] = self.result
    return d


Output.as_dict = _output_dict
Output.__repr__ = lambda self: (f"Output(t={self.t:g} s, fx={self.fx:g} N, fy={self.fy:g} N, x={self.x:g} m, "
                                f"flags={Flag(int(self.flags))!r}, result={self.result.name})")


def run(scenario, inputs=None, structured=False):
    """Runs the whole scenario (or the given inputs, shape (cycles, 4): u_x, u_y, rpm, depth) with the GIL
    released. structured=False: a dict of numpy arrays, one value per cycle (t, u_x, u_y, x, y, fx, fy, fz,
    torque, chip_max, flags); structured=True: one numpy structured array with a field per OUTPUT_FIELDS."""
    if not structured:
        return _run(scenario, inputs)
    ins = scenario.inputs() if inputs is None else _np.ascontiguousarray(inputs, dtype=_np.float64)
    if ins.ndim != 2 or ins.shape[1] != 4:
        raise ValueError("inputs must be an array of shape (cycles, 4): u_x (m), u_y (m), spindle_rpm, depth (m)")
    out = _np.zeros((ins.shape[0], len(OUTPUT_FIELDS)))
    Simulator(scenario).update_into(ins, out)
    return _np.rec.fromarrays(out.T, names=list(OUTPUT_FIELDS))


def summary(scenario):
    """Runs the scenario as `dexelmill run` does and returns its summary.json as a dict (forces and torque
    in N and N m, the chatter verdict, the online flag, the removed area or volume, RTF, flags)."""
    return _json.loads(_run_summary(scenario))


_read_dict = _core.Scenario.from_dict  # the reader itself (C++): the dict's values, no TOML text on the way


def scenario_from_dict(d, overrides=(), settings=None):
    """A Scenario from a dict of tables, e.g. {"tool": {"radius": 0.01, "teeth": 2}, "cutting": {...}};
    [[path.segment]] as {"path": {"segment": [{"to": [x, y]}, ...]}}. Keys and ranges as in a scenario file;
    read by the scenario files' reader from the values themselves. overrides: "table.key=value" strings;
    settings: a dict of tables whose keys replace the dict's and the overrides'."""
    if not isinstance(d, dict):
        raise ConfigError(f"a scenario must be a dict of tables, got {type(d).__name__}")
    return _read_dict(d, list(overrides), settings)


def _keys_doc():
    """The scenario keys as text, from the key table the reader checks against."""
    rows = []
    for k in keys():
        default = k["default"] or "-"
        rows.append(f"    {k['key']:<38} default {default:<16} allowed {k['allowed'] or '-'}\n        {k['meaning']}")
    return "Scenario keys (table.key, SI units unless stated):\n\n" + "\n".join(rows)


scenario_from_dict.__doc__ += "\n\n" + _keys_doc()
Scenario.from_dict = staticmethod(scenario_from_dict)
__doc__ += "\n" + _keys_doc()

from .study import Normal, Uniform, study  # noqa: E402  (the study module uses the names above)
