"""``flexrotor import openfast MAIN.fst --out DIR`` and ``flexrotor import windio FILE.yaml
--out DIR``: another tool's model as a definition folder (``turbines.importers``), its rated
wind speed from the steady BEM, and a PROVENANCE.md listing the source files and every
assumption."""
from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

from aero.operating import operating_curve
from turbines import DefinitionError, load_turbine, save_turbine
from turbines.importers.openfast import import_openfast
from turbines.importers.windio import import_windio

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
    wi = kinds.add_parser("windio", help="windIO v2 turbine file (IEA reference turbines)")
    wi.add_argument("file", help="windIO turbine YAML")
    wi.add_argument("--out", required=True, help="definition folder to write")
    wi.add_argument("--name", help="turbine name (default: the file's name field)")
    wi.add_argument("--efficiency", type=POSITIVE, default=1.0,
                    help="total drivetrain and generator efficiency (windIO gives none; 1)")
    wi.add_argument("--rated-wind", type=POSITIVE,
                    help="rated wind [m/s] (default: where the steady BEM reaches rated power)")
    wi.add_argument("--no-validate", action="store_true",
                    help="skip the schema check with the windio package")
    wi.add_argument("--force", action="store_true", help="overwrite a definition in --out")
    wi.add_argument("--json", action="store_true", help="print the summary as JSON")
    wi.set_defaults(func=_import_windio)
    return [of, wi]


def _out_dir(args):
    out = _writable_dir(args.out, "--out")
    if (out / "turbine.yaml").exists() and not args.force:
        raise DefinitionError("holds a definition already; use --force to overwrite it", None,
                              "--out", str(out))
    return out


def _import_openfast(args) -> int:
    out = _out_dir(args)
    imp = import_openfast(args.fst, name=args.name, beamdyn=args.beamdyn, discon=args.discon,
                          cut_in_m_s=args.cut_in, cut_out_m_s=args.cut_out,
                          rated_wind_m_s=args.rated_wind)
    return _finish(args, out, imp, f"flexrotor import openfast {Path(args.fst).name}")


def _import_windio(args) -> int:
    out = _out_dir(args)
    checked = False
    if not args.no_validate:
        checked = _validate_windio(args.file)
    imp = import_windio(args.file, name=args.name, rated_wind_m_s=args.rated_wind,
                        efficiency=args.efficiency)
    imp.notes.insert(0, "validated against the windIO turbine schema (windio package)" if checked
                     else "not validated: the windio package is not installed (pip install "
                          "'flexrotor[windio]') or --no-validate")
    return _finish(args, out, imp, f"flexrotor import windio {Path(args.file).name}")


def _validate_windio(path) -> bool:
    """Check the file against windIO's turbine schema when the windio package is installed."""
    try:
        import windIO
    except ImportError:
        return False
    if not Path(path).is_file():
        raise DefinitionError("windIO file not found", str(path))
    try:
        windIO.validate(str(path), schema_type="turbine/turbine_schema")
    except Exception as exc:        # jsonschema.ValidationError and YAML errors
        where = ".".join(str(p) for p in getattr(exc, "absolute_path", [])) or None
        message = str(getattr(exc, "message", exc)).splitlines()[0][:200]
        raise DefinitionError(f"not a valid windIO turbine file: {message}", str(path),
                              where) from None
    return True


def _finish(args, out, imp, command) -> int:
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
    atomic_write_bytes(out / "PROVENANCE.md", _provenance(command, imp).encode())
    loaded = load_turbine(out)            # what was written reads back as a definition
    s = loaded.summary()
    if args.json:
        print(json.dumps({"definition": str(out), "summary": s, "notes": imp.notes}, indent=2))
        return 0
    print(f"wrote {out / 'turbine.yaml'} ({loaded.name}): blade {s['blade_mass_kg']:.1f} kg, "
          f"tower {s['tower_mass_kg']:.1f} kg, RNA {s['rna_mass_kg']:.1f} kg, rated wind "
          f"{loaded.operation.rated_wind_m_s:g} m/s; assumptions in {out / 'PROVENANCE.md'}")
    return 0


def _provenance(command, imp) -> str:
    lines = [f"# {imp.definition.name}: imported", "",
             f"`{command}` read these files (SHA-256):", ""]
    for p in dict.fromkeys(imp.sources):
        digest = hashlib.sha256(Path(p).read_bytes()).hexdigest()[:16]
        lines.append(f"- `{p}` ({digest})")
    lines += ["", "The licence of the data is the deck's. Conversions and assumptions:", ""]
    lines += [f"- {n}" for n in imp.notes]
    return "\n".join(lines) + "\n"
