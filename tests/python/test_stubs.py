"""The type stubs python/opspace/_core.pyi against the compiled module: every
public name of opspace._core (functions, classes, and each class's methods and
properties) is in the stubs and nothing in the stubs is missing from the
module; every function's and method's parameters (names, order, defaults)
match the real signature (inspect.signature of the pyo3 text signature)."""

import ast
import inspect
import os

import opspace
import opspace._core as core

PKG = os.path.dirname(opspace.__file__)
PYI = os.path.join(PKG, "_core.pyi")


def stub_tree(path=PYI):
    with open(path, encoding="utf-8") as f:
        return ast.parse(f.read())


def stub_names(path=PYI):
    """{top-level name: node}, {class: {member: node}} of the stubs (private helpers `_x` left out)."""
    top, classes = {}, {}
    for node in stub_tree(path).body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top[node.name] = node
            if isinstance(node, ast.ClassDef):
                classes[node.name] = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top[node.target.id] = node
    return {k: v for k, v in top.items() if not k.startswith("_") or k == "__version__"}, classes


def public(names):
    return {n for n in names if not n.startswith("_")}


def test_stub_file_is_packaged_next_to_the_module():
    assert os.path.isfile(PYI)
    assert os.path.isfile(os.path.join(os.path.dirname(opspace.__file__), "py.typed"))


def test_every_public_name_of_the_module_is_in_the_stubs():
    top, _ = stub_names()
    module = public(dir(core)) | {"__version__"}
    assert {"linalg", "representations"} <= module
    assert module - set(top) == set(), f"missing from _core.pyi: {sorted(module - set(top))}"
    assert set(top) - module == set(), f"in _core.pyi but not in the module: {sorted(set(top) - module)}"


def test_every_class_member_is_in_the_stubs():
    _, classes = stub_names()
    for name, members in classes.items():
        cls = getattr(core, name)
        real = {n for n in public(vars(cls))}
        stub = public(members)
        assert real - stub == set(), f"{name}: missing from the stubs: {sorted(real - stub)}"
        assert stub - real == set(), f"{name}: in the stubs but not in the module: {sorted(stub - real)}"
        for n in stub:
            is_prop = isinstance(vars(cls)[n], property) or type(vars(cls)[n]).__name__ in ("getset_descriptor", "member_descriptor")
            decorated = any(isinstance(d, ast.Name) and d.id == "property" for d in members[n].decorator_list)
            assert is_prop == decorated, f"{name}.{n}: property in the module {is_prop}, in the stubs {decorated}"


def stub_params(node, drop_first):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args]
    defaults = [None] * (len(names) - len(a.defaults)) + [ast.literal_eval(d) for d in a.defaults]
    params = list(zip(names, defaults))
    # keyword-only parameters (an overload's `*, flag`) keep their place in the real signature
    params += [(x.arg, None if d is None else ast.literal_eval(d)) for x, d in zip(a.kwonlyargs, a.kw_defaults)]
    return params[1:] if drop_first else params


def real_params(obj):
    sig = inspect.signature(obj)
    out = []
    for p in sig.parameters.values():
        # (pyo3 renders a default it cannot spell, e.g. Some("quaternion"), as `...`; the stubs write `...` too)
        out.append((p.name, None if p.default is inspect.Parameter.empty else p.default))
    return out


def test_signatures_match():
    top, classes = stub_names()
    checked = 0
    for name, node in top.items():
        if isinstance(node, ast.FunctionDef):
            assert stub_params(node, False) == real_params(getattr(core, name)), name
            checked += 1
    for cname, members in classes.items():
        cls = getattr(core, cname)
        for mname, node in members.items():
            if mname.startswith("_") or any(isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list):
                continue
            # bound through the class: classmethods drop cls, methods keep self (dropped here)
            is_cls = any(isinstance(d, ast.Name) and d.id == "classmethod" for d in node.decorator_list)
            real = real_params(getattr(cls, mname))
            if not is_cls:
                real = real[1:]
            assert stub_params(node, True) == real, f"{cname}.{mname}: stub {stub_params(node, True)} vs real {real}"
            checked += 1
    assert checked >= 40, checked  # the functions and the methods of Robot, Trajectory, Controller, SimLog


def test_every_stub_has_a_docstring():
    top, classes = stub_names()
    for name, node in top.items():
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            assert ast.get_docstring(node), name
    for cname, members in classes.items():
        for mname, node in members.items():
            assert ast.get_docstring(node), f"{cname}.{mname}"


def is_overload(node):
    return any(isinstance(d, ast.Name) and d.id == "overload" for d in node.decorator_list)


def test_submodule_stubs_match_the_wrappers_and_the_extension():
    """opspace.linalg and opspace.representations re-export the functions of
    _core.linalg and _core.representations; their .pyi name every public
    function with the real parameters, and every function of the submodules is
    re-exported under some name."""
    for mod in (opspace.linalg, opspace.representations):
        sub = getattr(core, mod.__name__.rsplit(".", 1)[1])
        top, _ = stub_names(os.path.join(PKG, mod.__name__.rsplit(".", 1)[1] + ".pyi"))
        funcs = {}
        for node in stub_tree(os.path.join(PKG, mod.__name__.rsplit(".", 1)[1] + ".pyi")).body:
            if isinstance(node, ast.FunctionDef):
                funcs.setdefault(node.name, []).append(node)
        names = public(vars(mod)) - {"annotations"}
        assert names == set(funcs), f"{mod.__name__}: runtime {sorted(names - set(funcs))} vs stubs {sorted(set(funcs) - names)}"
        assert set(mod.__all__) == names
        for name, nodes in funcs.items():
            real = real_params(getattr(mod, name))
            # an overloaded function: the union of its overloads' parameters, in order, is the real list
            if len(nodes) == 1:
                assert stub_params(nodes[0], False) == real, f"{mod.__name__}.{name}"
            else:
                assert all(is_overload(n) for n in nodes)
                assert [p for p, _ in stub_params(nodes[0], False)] == [p for p, _ in real], f"{mod.__name__}.{name}"
            assert ast.get_docstring(nodes[0]), name
        exported = {id(getattr(mod, n)) for n in names}
        missing = [n for n in public(dir(sub)) if id(getattr(sub, n)) not in exported]
        assert missing == [], f"{sub.__name__}: not re-exported by {mod.__name__}: {missing}"
