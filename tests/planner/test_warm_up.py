"""The planner's warm-up compiles every kernel a live cycle can reach, so no cycle after it pays
for compilation (0.3-0.9 s each, seen live as "slow cycle ... critics 370 ms")."""

from __future__ import annotations

import subprocess
import sys
import textwrap

PROBE = textwrap.dedent("""
    import importlib, pkgutil, sys
    import numba
    from numba.core.registry import CPUDispatcher
    import services.planner.mppi as mppi
    import services.planner.costmap
    from services.planner.do_mppi import MPPIPlanner
    from services.planner.params import load_params
    from services.planner.variants import with_variant
    from dompi.planning import Footprint

    params = with_variant(load_params(), sys.argv[1])
    planner = MPPIPlanner(params, dynamic=sys.argv[1] != "mppi")
    used = {type(c).__module__ for c in planner.optimizer.critics}
    used |= {"services.planner.costmap", "services.planner.mppi.motion_model",
             "services.planner.mppi.update", "services.planner.mppi.critic_data"}
    planner.warm_up(Footprint())
    if planner.lane is not None:
        used.add("services.planner.lane")
    cold = []
    for name in sorted(used):
        module = importlib.import_module(name)
        kernels = {a: f for a, f in vars(module).items()
                   if isinstance(f, CPUDispatcher) and f.__module__ == name}
        # a helper called only from compiled code is compiled into its caller
        helpers = {n for f in kernels.values() for n in f.py_func.__code__.co_names}
        for attr, fn in kernels.items():
            if attr not in helpers and not fn.signatures:
                cold.append(f"{name}.{attr}")
    planner.close()
    print("COLD", " ".join(cold))
""")


def _cold_kernels(variant: str) -> list[str]:
    out = subprocess.run([sys.executable, "-c", PROBE, variant], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("COLD"))
    return line.split()[1:]


def test_warm_up_compiles_every_kernel_of_the_service_planner():
    from services.planner.params import load_params
    variant = load_params().service.variant
    assert _cold_kernels(variant) == []


def test_warm_up_compiles_every_kernel_of_standard_mppi():
    assert _cold_kernels("mppi") == []
