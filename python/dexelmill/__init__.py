"""dexelmill: milling forces and regenerative chatter in the time domain (dexel model).

The same Scenario, Simulator.update, run and lobes as the command-line program, SI units:

    import dexelmill
    sc = dexelmill.Scenario.load("examples/table2.toml", ["cutting.depth=0.03"])
    r = dexelmill.run(sc)                  # dict of numpy arrays: t, fx, fy, x, ...
    sim = dexelmill.Simulator(sc)          # or step by step:
    out = sim.update(-0.01, 0.0, 600.0, 0.01)

Bad input raises dexelmill.ConfigError (a ValueError) naming the key and the allowed range.
"""
import json as _json

from ._core import ConfigError, Scenario, Simulator, keys, lobes, run  # noqa: F401
from ._core import run_summary as _run_summary

__all__ = ["ConfigError", "Scenario", "Simulator", "keys", "lobes", "run", "scenario_from_dict", "summary", "study",
           "Uniform", "Normal"]


def summary(scenario):
    """Runs the scenario as `dexelmill run` does and returns its summary.json as a dict (forces and torque
    in N and N m, the chatter verdict, the online flag, the removed area or volume, RTF, flags)."""
    return _json.loads(_run_summary(scenario))


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise ConfigError(f"scenario value {v!r}: allowed numbers, strings, booleans and lists of them")


def _dict_text(d):
    """A dict of tables as a scenario file's TOML text."""
    lines = []
    for table, keys in d.items():
        if not isinstance(keys, dict):
            raise ConfigError(f"scenario table {table!r} must be a dict of keys")
        lines.append(f"[{table}]")
        arrays = []
        for k, v in keys.items():
            if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
                arrays.append((k, v))
            else:
                lines.append(f"{k} = {_toml_value(v)}")
        for k, items in arrays:
            for item in items:
                lines.append(f"[[{table}.{k}]]")
                lines.extend(f"{ik} = {_toml_value(iv)}" for ik, iv in item.items())
    return "\n".join(lines) + "\n"


def scenario_from_dict(d, overrides=()):
    """A Scenario from a dict of tables, e.g. {"tool": {"radius": 0.01, "teeth": 2}, "cutting": {...}};
    [[path.segment]] as {"path": {"segment": [{"to": [x, y]}, ...]}}. Keys and ranges as in a scenario file."""
    return Scenario.from_toml(_dict_text(d), list(overrides))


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
