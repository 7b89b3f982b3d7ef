"""``flexrotor import openfast MAIN.fst --out DIR``: an OpenFAST deck as a definition folder
(``turbines.importers.openfast``), its rated wind speed from the steady BEM, and a
PROVENANCE.md listing the source files and every assumption."""
from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from aero.operating import operating_curve
from turbines import DefinitionError, load_turbine, save_turbine
from turbines.importers.openfast import import_openfast

from .cli_args import POSITIVE, _writable_dir
from .progress import Bar
from .results import atomic_write_bytes


def add_import_parser(sub) -> list:
    """The ``import`` command; returns its format sub-commands."""
    imp = sub.add_parser("import", help="import another tool's turbine model as a definition")
    kinds = imp.add_subparsers(dest="format", required=True, metavar="FORMAT",
                               help="the source format: openfast")
    of = kinds.add_parser("openfast", help="OpenFAST deck: ElastoDyn, AeroDyn 15, AirfoilInfo, "
                                           "ServoDyn, optional BeamDyn blade and DISCON.IN")
    of.add_argument("fst", help="main OpenFAST input file (.fst)")
    of.add_argument("--out", required=True, help="definition folder to write")
    of.add_argument("--name", help="turbine name (default: the .fst file's stem)")
    of.add_argument("--beamdyn", help="BeamDyn blade file for EA, GJ, kGA and rotary inertia "
                                      "(default: the deck's BDBldFile, else assumptions)")
    of.add_argument("--discon", help="ROSCO DISCON.IN for rated power and speed, minimum "
                                     "speed, fine pitch and optimal TSR (default: ServoDyn's "
                                     "DLL_InFile)")
    of.add_argument("--cut-in", type=POSITIVE, default=3.0, help="cut-in wind [m/s] (3)")
    of.add_argument("--cut-out", type=POSITIVE, default=25.0, help="cut-out wind [m/s] (25)")
    of.add_argument("--rated-wind", type=POSITIVE,
                    help="rated wind [m/s] (default: where the steady BEM reaches rated power)")
    of.add_argument("--force", action="store_true", help="overwrite a definition in --out")
    of.add_argument("--json", action="store_true", help="print the summary as JSON")
    of.set_defaults(func=_import_openfast)
    return [of]


def _import_openfast(args) -> int:
    out = _writable_dir(args.out, "--out")
    if (out / "turbine.yaml").exists() and not args.force:
        raise DefinitionError("holds a definition already; use --force to overwrite it", None,
                              "--out", str(out))
    imp = import_openfast(args.fst, name=args.name, beamdyn=args.beamdyn, discon=args.discon,
                          cut_in_m_s=args.cut_in, cut_out_m_s=args.cut_out,
                          rated_wind_m_s=args.rated_wind)
    defn = imp.definition
    if args.rated_wind is None:
        with Bar("rated wind", "point", quiet=args.quiet) as bar:
            _, summary = operating_curve(defn, [defn.operation.cut_in_wind_m_s], progress=bar)
        op = dataclasses.replace(defn.operation, rated_wind_m_s=round(summary["rated_wind_m_s"],
                                                                      3))
        defn = dataclasses.replace(defn, operation=op)
        imp.notes.append(f"operation: rated wind {op.rated_wind_m_s:g} m/s, where the steady "
                         "BEM (rigid rotor) reaches rated power")
    save_turbine(defn, out)
    atomic_write_bytes(out / "PROVENANCE.md", _provenance(args.fst, imp).encode())
    loaded = load_turbine(out)            # what was written reads back as a definition
    s = loaded.summary()
    if args.json:
        print(json.dumps({"definition": str(out), "summary": s, "notes": imp.notes}, indent=2))
        return 0
    print(f"wrote {out / 'turbine.yaml'} ({loaded.name}): blade {s['blade_mass_kg']:.1f} kg, "
          f"tower {s['tower_mass_kg']:.1f} kg, RNA {s['rna_mass_kg']:.1f} kg, rated wind "
          f"{loaded.operation.rated_wind_m_s:g} m/s; assumptions in {out / 'PROVENANCE.md'}")
    return 0


def _provenance(fst, imp) -> str:
    lines = [f"# {imp.definition.name}: imported from an OpenFAST deck", "",
             f"`flexrotor import openfast {Path(fst).name}` read these files (SHA-256):", ""]
    for p in dict.fromkeys(imp.sources):
        digest = hashlib.sha256(Path(p).read_bytes()).hexdigest()[:16]
        lines.append(f"- `{p}` ({digest})")
    lines += ["", "The licence of the data is the deck's. Conversions and assumptions:", ""]
    lines += [f"- {n}" for n in imp.notes]
    return "\n".join(lines) + "\n"
