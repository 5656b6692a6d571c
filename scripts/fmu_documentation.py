"""documentation/index.html of a dexelmill FMU: its variables from modelDescription.xml (names, causality,
type, unit, start value, description with the allowed range). Usage: fmu_documentation.py XML HTML"""
import html
import sys
import xml.etree.ElementTree as ET

root = ET.parse(sys.argv[1]).getroot()
version = root.get("fmiVersion")
rows = []
for v in root.find("ModelVariables"):
    if v.tag == "ScalarVariable":  # FMI 2: the type is a child
        t = v[0]
        typ, start, unit = t.tag, t.get("start", ""), t.get("unit", "")
    else:
        typ, unit = v.tag, v.get("unit", "")
        s = v.find("Start")
        start = s.get("value") if s is not None else v.get("start", "")
    rows.append((v.get("name"), v.get("causality"), typ, unit, start, v.get("description", "")))

out = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>dexelmill FMU (FMI {version})</title>",
       "<style>body{font-family:sans-serif}td,th{border:1px solid #ccc;padding:2px 6px}</style></head><body>",
       f"<h1>dexelmill co-simulation FMU (FMI {version})</h1>",
       f"<p>{html.escape(root.get('description', ''))}.</p>",
       "<p>Each communication step runs whole cycles (simulation.dt * simulation.substeps); other step sizes are "
       "refused with an error naming the cycle. u_x, u_y are the commanded position at the end of the step. "
       "Parameters are read at the end of initialization: the scenario file (scenario_file, else "
       "resources/default.toml) with every parameter that differs from its start value as an override; an out-of-range "
       "value is refused with the key and the range in the log. Non-finite inputs are refused for the step "
       "(flags bit 2, outputs held, fmiWarning). The FMU state can be saved, restored and serialized. "
       "Rebuild the binary from sources/ with sources/build.sh.</p>",
       "<table><tr><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>description</th></tr>"]
for r in rows:
    out.append("<tr>" + "".join(f"<td>{html.escape(x or '')}</td>" for x in r) + "</tr>")
out.append("</table></body></html>")
open(sys.argv[2], "w").write("\n".join(out) + "\n")
