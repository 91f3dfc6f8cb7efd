"""The layering: the MPI package is plumbing under the run loop, never above it."""

import subprocess
import sys


def _modules_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    return set(out.stdout.split())


def test_importing_solver_parallel_imports_nothing_of_the_run_loop():
    loaded = _modules_after("import solver.parallel")
    assert "solver.parallel" in loaded
    assert not {m for m in loaded if m == "solver.run" or m.startswith("solver.run.")}
    assert "mpi4py" not in loaded  # nor MPI


def test_the_sph_core_imports_neither_mpi_plumbing_nor_the_run_loop():
    loaded = _modules_after("import solver.sph, solver.sph.integrator")
    assert "solver.sph.integrator" in loaded
    assert not {m for m in loaded if m.startswith(("solver.parallel", "solver.run", "mpi4py"))}
