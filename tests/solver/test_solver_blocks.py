"""The ownership table (``fourdof.blocks``) is consistent with the code that runs."""

import ast
import importlib
import inspect
from pathlib import Path

import fourdof
from fourdof.blocks import BLOCKS
from fourdof.solver import assembly, start

REPO = Path(__file__).resolve().parents[2]


def _resolve(module: str, dotted: str):
    mod = importlib.import_module(module)
    head, *rest = dotted.split(".")
    if not hasattr(mod, head):  # a submodule of the block (kinematics.wheel, solver.core)
        obj = importlib.import_module(f"{module}.{head}")
    else:
        obj = getattr(mod, head)
    if head in ("TireModel", "AxleKinematics"):
        obj = getattr(importlib.import_module(f"{module}.base"), head)
    for part in rest:
        obj = getattr(obj, part)
    return obj


def test_every_listed_function_exists_in_its_block():
    for b in BLOCKS:
        assert b.functions, b.name
        for f in b.functions:
            assert callable(_resolve(b.module, f)), (b.name, f)


def test_the_assembly_calls_the_blocks_equations():
    # the chain (assembly) and its start estimate (solver.start)
    trees = [ast.parse(inspect.getsource(m)) for m in (assembly, start)]
    called = set()
    for node in (n for tree in trees for n in ast.walk(tree)):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
            base = node.func.value
            if isinstance(base, ast.Name):
                called.add((base.id, node.func.attr))
    # every function of roll, chassis, balance, springs and kinematics.wheel the assembly
    # calls is listed under its block, and every listed one of those modules is called
    listed = {("roll", f) for f in _fns("roll / load transfer")}
    listed |= {("chassis", f) for f in _fns("chassis")}
    listed |= {("balance", f) for f in _fns("lateral & yaw balance")}
    listed |= {("springs", f) for f in _fns("springs & bars") if f != "roll_stiffness"}
    listed |= {("wheel", f.split(".")[1]) for f in _fns("kinematics") if f.startswith("wheel.")}
    module_calls = {c for c in called if c[0] in ("roll", "chassis", "balance", "springs", "wheel")}
    # the start estimate and the static rates are called at construction, not in the chain
    extra = {("roll", "unsprung_transfer"), ("springs", "spring_preloads"),
             ("springs", "elastic_constants"), ("springs", "static_rates"),
             ("springs", "series")}
    assert module_calls - extra <= listed
    # result-only functions (the split, the parts) are used by fourdof.solver.result
    result_only = {("roll", "load_transfer_split"), ("roll", "longitudinal_load_transfer_split"),
                   ("springs", "elastic_parts_from")}
    assert listed - result_only <= module_calls


def _fns(name):
    return next(b for b in BLOCKS if b.name == name).functions


def test_every_output_is_a_key_of_a_solved_result():
    v = fourdof.load_vehicle(REPO / "examples/formula_ford_a/vehicle.toml")
    d = fourdof.solve(v, ay=8.0, radius=50.0).to_dict()
    for b in BLOCKS:
        for out in b.gives:
            if "." not in out:
                assert out in d, out
                continue
            group, key = out.split(".", 1)
            if group == "corners":
                assert all(key in d["corners"][c] for c in d["corners"]), out
            elif group == "axles":
                assert all(key in d["axles"][a] for a in d["axles"]), out
            else:
                assert key in d[group], out
