"""Checks an FMU's modelDescription.xml against the rules of the FMI 2.0 and 3.0 texts that an
importer's validation applies (FMPy's `validate`, for one, refused dexelmill's FMI 3 FMU for lacking
the independent variable). No FMI XSD ships with Debian: the rules are written out here from the
standard's text, each with its section.

    fmu_validate.py FMU...      exit 0 when every FMU passes; each problem is printed
"""
import re
import sys
import zipfile
import xml.etree.ElementTree as ET

# Legal causality / variability / initial combinations (FMI 2.0.4 section 2.2.7, FMI 3.0 section
# 2.4.7.4, tables of causality, variability and initial). None: no initial attribute, which for an
# output means "calculated", and which inputs and the independent variable must not have.
LEGAL = {
    ("parameter", "fixed"): {"exact"},
    ("parameter", "tunable"): {"exact"},
    ("input", "discrete"): {None},
    ("input", "continuous"): {None},
    ("output", "discrete"): {None, "calculated", "exact", "approx"},
    ("output", "continuous"): {None, "calculated", "exact", "approx"},
    ("output", "constant"): {"exact"},
    ("independent", "continuous"): {None},
}
REAL = {"Real", "Float32", "Float64"}
# variableNamingConvention="structured" (FMI 2.0.4 section 2.2.9, FMI 3.0 section 2.4.7.5): names
# of identifiers with array indices, joined by dots (quoted names are not used here).
STRUCTURED = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+(,[0-9]+)*\])?(\.[A-Za-z_][A-Za-z0-9_]*(\[[0-9]+(,[0-9]+)*\])?)*$")


def variables(root, version):
    """(element, name, type, attributes, has_start) of every model variable, in order."""
    out = []
    for v in root.find("ModelVariables"):
        if version == 2:
            typ = v[0]
            out.append((v, v.get("name"), typ.tag, dict(v.attrib) | {"unit": typ.get("unit")},
                        typ.get("start") is not None))
        else:
            start = v.get("start") is not None or v.find("Start") is not None
            out.append((v, v.get("name"), v.tag, dict(v.attrib), start))
    return out


def check(path):
    problems = []
    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        names_in_zip = z.namelist()
    version = 2 if root.get("fmiVersion") == "2.0" else 3 if root.get("fmiVersion", "").startswith("3.") else 0
    if version == 0:
        return [f"fmiVersion {root.get('fmiVersion')!r} is neither 2.0 nor 3.0"]
    token = "guid" if version == 2 else "instantiationToken"
    if not root.get(token):
        problems.append(f"no {token}")
    cs = root.find("CoSimulation")
    if cs is None or not cs.get("modelIdentifier"):
        problems.append("no CoSimulation element with a modelIdentifier")
    else:
        platform = "linux64" if version == 2 else "x86_64-linux"
        binary = f"binaries/{platform}/{cs.get('modelIdentifier')}.so"
        if binary not in names_in_zip:
            problems.append(f"{binary} is not in the archive (modelIdentifier names the binary)")
    if any("\\" in n for n in names_in_zip):
        problems.append("a path in the archive contains a backslash")
    units = {u.get("name") for u in root.iter("Unit")}
    vs = variables(root, version)
    seen_names, seen_vrs = set(), {}
    independent = 0
    for element, name, typ, a, has_start in vs:
        where = f"variable {name!r}"
        if name in seen_names:
            problems.append(f"{where}: the name is not unique")
        seen_names.add(name)
        if root.get("variableNamingConvention") == "structured" and not STRUCTURED.match(name or ""):
            problems.append(f"{where}: not a structured name")
        vr = a.get("valueReference")
        if vr is None:
            problems.append(f"{where}: no valueReference")
        elif vr in seen_vrs:
            problems.append(f"{where}: valueReference {vr} is also {seen_vrs[vr]!r}'s")
        else:
            seen_vrs[vr] = name
        causality = a.get("causality", "local")
        variability = a.get("variability", "continuous" if typ in REAL else "discrete")
        initial = a.get("initial")
        if typ not in REAL and variability == "continuous":
            problems.append(f"{where}: a {typ} cannot be continuous")
        if initial not in LEGAL.get((causality, variability), set()):
            problems.append(f"{where}: causality {causality!r}, variability {variability!r}, initial {initial!r} "
                            "is not a legal combination")
        needs_start = causality in ("parameter", "input") or initial in ("exact", "approx")
        if needs_start and not has_start:
            problems.append(f"{where}: no start value (required for causality {causality!r})")
        if (causality == "independent" or (causality == "output" and initial in (None, "calculated"))) and has_start:
            problems.append(f"{where}: a start value is not allowed for causality {causality!r}")
        if causality == "independent":
            independent += 1
            if typ not in REAL:
                problems.append(f"{where}: the independent variable must be a floating-point type")
        if a.get("unit") and a["unit"] not in units:
            problems.append(f"{where}: unit {a['unit']!r} is not in UnitDefinitions")
    if version == 3 and independent != 1:
        problems.append(f"{independent} independent variables: FMI 3.0 requires exactly one (section 2.4.7.4)")
    if version == 2 and independent > 1:
        problems.append(f"{independent} independent variables: FMI 2.0 allows at most one")

    # ModelStructure: every output once among the outputs, and the initial unknowns are the outputs
    # whose initial is approx or calculated (no calculated parameters or states here).
    ms = root.find("ModelStructure")
    outputs = [i for i, (_, _, _, a, _) in enumerate(vs) if a.get("causality") == "output"]
    initial_unknowns = [i for i in outputs if vs[i][3].get("initial") in (None, "approx", "calculated")]
    if version == 2:
        listed = [int(u.get("index")) - 1 for u in ms.find("Outputs")] if ms.find("Outputs") is not None else []
        listed_init = ([int(u.get("index")) - 1 for u in ms.find("InitialUnknowns")]
                       if ms.find("InitialUnknowns") is not None else [])
    else:
        by_vr = {a.get("valueReference"): i for i, (_, _, _, a, _) in enumerate(vs)}
        listed = [by_vr.get(u.get("valueReference"), -1) for u in ms.findall("Output")]
        listed_init = [by_vr.get(u.get("valueReference"), -1) for u in ms.findall("InitialUnknown")]
    if sorted(listed) != outputs:
        problems.append("ModelStructure: the outputs listed are not exactly the variables with causality 'output'")
    if sorted(listed_init) != initial_unknowns:
        problems.append("ModelStructure: the initial unknowns are not exactly the calculated outputs")
    return problems


def main(paths):
    failed = 0
    for p in paths:
        problems = check(p)
        for q in problems:
            print(f"FAIL {p}: {q}")
        failed += bool(problems)
        print(f"{p}: {'valid' if not problems else f'{len(problems)} problems'}")
    print(f"{len(paths) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
