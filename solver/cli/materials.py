"""``python -m solver materials [NAME] [--hel]``: the library, one set, or its HEL in the kernel.

With ``--hel`` the Hugoniot elastic limit of the set is measured in the point driver
(:func:`solver.materials.drivers.uniaxial_strain_hel`) and printed beside the set's HEL (ceramic)
or the elastic closed form (metal).
"""

from __future__ import annotations

import json
import math
import textwrap

from solver.cli import UsageError

#: display unit of each parameter (value divided by the factor); others are printed as is
_UNITS = {
    "density": ("kg/m3", 1.0),
    "shear_modulus": ("GPa", 1e9),
    "bulk_modulus": ("GPa", 1e9),
    "specific_heat": ("J/kg/K", 1.0),
    "ultimate_strength": ("MPa", 1e6),
    "spall_pressure": ("GPa", 1e9),
    "a": ("MPa", 1e6),
    "b": ("MPa", 1e6),
    "melting_temperature": ("K", 1.0),
    "room_temperature": ("K", 1.0),
    "reference_strain_rate": ("1/s", 1.0),
    "c0": ("m/s", 1.0),
    "tensile_strength": ("GPa", 1e9),
    "hel": ("GPa", 1e9),
    "phel": ("GPa", 1e9),
    "k1": ("GPa", 1e9),
    "k2": ("GPa", 1e9),
    "k3": ("GPa", 1e9),
}
#: JH-2 coefficients a, b are dimensionless (unlike Johnson-Cook's A, B)
_DIMENSIONLESS_IN = {"jh2": {"a", "b"}}


def add_parser(sub) -> None:
    """Register the ``materials`` command."""
    p = sub.add_parser(
        "materials",
        help="list the material library, or print one parameter set",
        description="Without NAME: every material with its kind, density and source. With NAME "
        "(case-insensitive): all its constants (MPa/GPa at this edge, SI inside). With --hel: "
        "the Hugoniot elastic limit of the set as the kernel gives it, first yield of one point "
        "driven in uniaxial strain, beside the set's HEL (ceramic) or the elastic closed form "
        "Y (1 - nu)/(1 - 2 nu) (metal).",
    )
    p.add_argument("name", nargs="?", help="material name, e.g. SiC, Steel4340, Al6061-T651")
    p.add_argument("--file", help="read the material from a TOML file (SI units) instead")
    p.add_argument("--json", action="store_true",
                   help="print JSON (SI units; with --hel, GPa as the keys say)")
    p.add_argument("--hel", action="store_true",
                   help="measure the uniaxial-strain elastic limit (HEL) in the point driver")
    p.add_argument("--rate", type=float, default=1.0, metavar="1/S",
                   help="equivalent strain rate of the --hel run (default 1, the JH-2 and "
                   "Johnson-Cook reference rate of most sets)")


def _fmt(section: str, key: str, value) -> str:
    if isinstance(value, float):
        unit, factor = _UNITS.get(key, ("", 1.0))
        if key in _DIMENSIONLESS_IN.get(section, ()):
            unit, factor = "", 1.0
        if math.isinf(value) or math.isnan(value):
            return f"{value}"
        return f"{value / factor:.6g} {unit}".rstrip()
    return str(value)


def _print_material(m) -> None:
    from solver.materials import jh2_hel_state, material_as_dict

    d = material_as_dict(m)
    source = d.pop("source")
    print(f"{m.name} ({m.kind})")
    for key, value in d.items():
        if isinstance(value, dict):
            print(f"  [{key}]")
            for k2, v2 in value.items():
                print(f"    {k2:<24} {_fmt(key, k2, v2)}")
        elif key not in ("name", "kind"):
            print(f"  {key:<26} {_fmt('', key, value)}")
    print(f"  {'poisson_ratio (derived)':<26} {m.poisson_ratio:.4g}")
    if m.kind == "ceramic":
        h = jh2_hel_state(m)
        print(f"  {'HEL state (derived)':<26} mu_HEL {h.mu:.5g}, P {h.pressure / 1e9:.4g} GPa "
              f"(PHEL used by the model {h.published_phel / 1e9:.4g} GPa), "
              f"sigma {h.sigma / 1e9:.4g} GPa")
        print(f"  {'intact at HEL (derived)':<26} A (1 + T/PHEL)^N = {h.intact_at_hel:.4g} "
              "(1: the intact curve passes through the HEL)")
    print("  source:")
    print(textwrap.indent(textwrap.fill(source, 94), "    "))


def hel_report(material, strain_rate: float = 1.0) -> dict:
    """The ``--hel`` numbers of one material (GPa where the key says so).

    Keys: ``material``, ``kind``, ``strain_rate`` (equivalent, 1/s), ``hel_gpa`` (the driver's
    longitudinal stress at first yield), ``hel_table_gpa`` (the set's HEL; None for a metal),
    ``hel_closed_form_gpa`` (metal: ``Y (1 - nu)/(1 - 2 nu)``; None for a ceramic),
    ``relative_difference`` (``hel_gpa`` over the table or closed-form value, minus 1),
    ``pressure_at_yield_gpa``, ``von_mises_at_yield_gpa``, ``mu_at_yield`` and ``phel_gpa`` (the
    set's PHEL; None for a metal).
    """
    from solver.materials.drivers import uniaxial_strain_hel

    if not (math.isfinite(strain_rate) and strain_rate > 0.0):
        raise UsageError(f"--rate must be a positive number, got {strain_rate!r}")
    e = uniaxial_strain_hel(material, strain_rate)
    ceramic = material.kind == "ceramic"
    return {
        "material": material.name,
        "kind": material.kind,
        "strain_rate": strain_rate,
        "hel_gpa": e.hel / 1e9,
        "hel_table_gpa": e.reference / 1e9 if ceramic else None,
        "hel_closed_form_gpa": None if ceramic else e.reference / 1e9,
        "relative_difference": e.hel / e.reference - 1.0,
        "pressure_at_yield_gpa": e.pressure / 1e9,
        "von_mises_at_yield_gpa": e.von_mises / 1e9,
        "mu_at_yield": e.mu,
        "phel_gpa": material.jh2.phel / 1e9 if ceramic else None,
    }


def _print_hel(r: dict) -> None:
    print(f"{r['material']} ({r['kind']}): first yield in uniaxial strain (point driver) at an "
          f"equivalent strain rate of {r['strain_rate']:g} 1/s")
    diff = f"(driver {100.0 * r['relative_difference']:+.2f} %)"
    print(f"  {'HEL, driver':<32} {r['hel_gpa']:.4g} GPa")
    if r["kind"] == "ceramic":
        print(f"  {'HEL of the set (table)':<32} {r['hel_table_gpa']:.4g} GPa {diff}")
    else:
        print(f"  {'closed form Y (1-nu)/(1-2nu)':<32} {r['hel_closed_form_gpa']:.4g} GPa {diff}")
    print(f"  {'pressure at yield':<32} {r['pressure_at_yield_gpa']:.4g} GPa"
          + (f" (PHEL of the set {r['phel_gpa']:.4g} GPa)" if r["phel_gpa"] is not None else ""))
    print(f"  {'von Mises stress at yield':<32} {r['von_mises_at_yield_gpa']:.4g} GPa")
    print(f"  {'compression mu at yield':<32} {r['mu_at_yield']:.4g}")


def run(args) -> int:
    """List the library, print one material, or measure its HEL."""
    from solver.materials import get_material, load_material_toml, material_as_dict, material_names
    from solver.materials.toml_io import json_safe

    if args.file and args.name:
        raise UsageError("give either NAME or --file, not both")
    if args.hel:
        if not (args.file or args.name):
            raise UsageError("--hel needs a material: NAME or --file")
        m = load_material_toml(args.file) if args.file else get_material(args.name)
        report = hel_report(m, args.rate)
        if args.json:
            print(json.dumps(report, indent=1))
        else:
            _print_hel(report)
        return 0
    if args.file:
        mats = [load_material_toml(args.file)]
    elif args.name:
        mats = [get_material(args.name)]
    else:
        mats = [get_material(n) for n in material_names()]
    if args.json:
        print(json.dumps([json_safe(material_as_dict(m)) for m in mats], indent=1))
        return 0
    if args.file or args.name:
        _print_material(mats[0])
        return 0
    for m in mats:
        print(f"{m.name:<18} {m.kind:<8} {m.density:7.0f} kg/m3")
        print(textwrap.indent(textwrap.fill(m.source, 94), "    "))
    return 0
