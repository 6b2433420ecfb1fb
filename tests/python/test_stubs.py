"""The shipped type stub python/sins/_core.pyi must list every public name of the extension
(regenerate with scripts/stubs.sh after changing the bindings)."""
import ast
import pathlib

import sins


def test_stub_lists_every_public_name():
    stub = pathlib.Path(sins.__file__).with_name("_core.pyi")
    assert stub.exists(), "python/sins/_core.pyi is not shipped"
    tree = ast.parse(stub.read_text())
    declared = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            declared.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared.add(node.target.id)
        elif isinstance(node, ast.Assign):
            declared.update(t.id for t in node.targets if isinstance(t, ast.Name))
    public = {n for n in dir(sins._core) if not n.startswith("_")}
    missing = sorted(public - declared)
    assert not missing, f"names missing from _core.pyi (run scripts/stubs.sh): {missing}"
    assert (pathlib.Path(sins.__file__).with_name("py.typed")).exists()
