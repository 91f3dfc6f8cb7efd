"""The material library: named parameter sets read from TOML files.

The built-in sets are the files of ``solver/data/materials/`` (one set per file, each with its
source and every correction made to it; format: :mod:`~.toml_io`), read in the order of their
file names when first asked for. A :class:`MaterialLibrary` is immutable: a user's sets make a
new library (:meth:`MaterialLibrary.with_materials`, :meth:`MaterialLibrary.from_folder`), or
are named by their file, ``get_material("path/to/my_steel.toml")``, wherever a library name is
accepted.

Look-ups are case-insensitive and ignore ``-``, ``_``, ``.`` and spaces, so ``"steel_4340"``,
``"STEEL4340"`` and ``"Steel4340"`` name the same set.

Examples
--------
>>> from solver.materials import get_material, material_names
>>> get_material("steel_4340").density
7850.0
>>> material_names()[:2]
('SiC', 'SiC-paper-table1')
"""

from __future__ import annotations

import functools
from collections.abc import Iterable, Iterator
from pathlib import Path
from types import MappingProxyType

from solver.materials.params import Material
from solver.materials.toml_io import load_material_toml, material_from_dict, read_toml

#: folder of the built-in sets (package data)
BUILTIN_FOLDER = Path(__file__).resolve().parent.parent / "data" / "materials"


def normalise_name(name: str) -> str:
    """Look-up key of a material name: lower case, without ``-``, ``_``, ``.`` and spaces."""
    return "".join(ch for ch in str(name).lower() if ch not in "-_. ")


def is_material_file(name) -> bool:
    """Whether a material name is a file to read: a Path, or a name ending in ``.toml``."""
    return isinstance(name, Path) or str(name).lower().endswith(".toml")


class MaterialLibrary:
    """An immutable set of materials, looked up by name.

    Parameters
    ----------
    materials : iterable of Material
        The sets, in the order :meth:`names` lists them.

    Raises
    ------
    ValueError
        If two sets share a look-up name (see :func:`normalise_name`).
    """

    def __init__(self, materials: Iterable[Material] = ()):
        by_key: dict[str, Material] = {}
        for m in materials:
            if not isinstance(m, Material):
                raise ValueError(f"expected a Material, got {type(m).__name__}")
            key = normalise_name(m.name)
            if key in by_key:
                raise ValueError(f"material {m.name!r} already exists (as "
                                 f"{by_key[key].name!r})")
            by_key[key] = m
        self._by_key = MappingProxyType(by_key)

    @classmethod
    def from_folder(cls, folder: str | Path, base: MaterialLibrary | None = None
                    ) -> MaterialLibrary:
        """The sets of ``base`` (none by default) and those of every ``*.toml`` in ``folder``.

        Files are read in the order of their names; a file's ``base = "name"`` may name a set
        of ``base`` or of a file read before it.

        Raises
        ------
        ValueError
            If the folder is missing, a file is bad (the message names it and the key) or a
            name is taken.
        """
        folder = Path(folder)
        if not folder.is_dir():
            raise ValueError(f"no such material folder: {folder}")
        library = base if base is not None else cls()
        for path in sorted(folder.glob("*.toml")):
            material = material_from_dict(read_toml(path), where=str(path), resolve=library.get)
            library = library.with_materials(material)
        return library

    def with_materials(self, *materials: Material, replace: bool = False) -> MaterialLibrary:
        """A new library: this one and ``materials`` (appended, or in place of a same name).

        Raises
        ------
        ValueError
            If a name is taken and ``replace`` is False.
        """
        current = dict(self._by_key)
        for m in materials:
            key = normalise_name(getattr(m, "name", ""))
            if key in current and not replace:
                raise ValueError(f"material {m.name!r} already exists (pass replace=True)")
            current[key] = m
        return MaterialLibrary(current.values())

    def names(self) -> tuple[str, ...]:
        """Names of every set, in library order."""
        return tuple(m.name for m in self._by_key.values())

    def get(self, name: str | Path) -> Material:
        """The set of that name, or the set in that ``.toml`` file.

        Names are case-insensitive; ``-``, ``_``, ``.`` and spaces are ignored. A name ending
        in ``.toml`` (or a Path) is read as a file; its ``base`` is looked up in this library.

        Raises
        ------
        ValueError
            For an unknown name (the message lists the known ones) or a bad file.
        """
        if is_material_file(name):
            return load_material_toml(name, library=self)
        key = normalise_name(name)
        if key not in self._by_key:
            known = ", ".join(self.names()) or "none"
            raise ValueError(f"unknown material {name!r} (known: {known}; or a path to a "
                             ".toml file)")
        return self._by_key[key]

    def __contains__(self, name) -> bool:
        return normalise_name(name) in self._by_key

    def __iter__(self) -> Iterator[Material]:
        return iter(self._by_key.values())

    def __len__(self) -> int:
        return len(self._by_key)

    def __repr__(self) -> str:
        return f"MaterialLibrary({', '.join(self.names())})"


@functools.cache
def builtin_library() -> MaterialLibrary:
    """The built-in sets (``solver/data/materials``), read once."""
    return MaterialLibrary.from_folder(BUILTIN_FOLDER)


def material_names() -> tuple[str, ...]:
    """Names of every built-in set, in library order."""
    return builtin_library().names()


def get_material(name: str | Path) -> Material:
    """The built-in set of that name, or the set in that ``.toml`` file.

    See :meth:`MaterialLibrary.get`.

    Raises
    ------
    ValueError
        For an unknown name (the message lists the known ones) or a bad file.
    """
    return builtin_library().get(name)
