"""Count the public functions and classes of the library layer and how many
have numpydoc Parameters / Returns / Examples sections.

    python docs/tools/docstring_coverage.py [--list]

The library layer is every module of ``zfl_analysis`` outside
``zfl_analysis.paper`` and ``zfl_analysis.cli`` (layers 0-7 of
docs/architecture.md) whose name has no leading underscore; a module's
public names are its ``__all__`` (or, without one, its names without a
leading underscore), counting only functions and classes defined in it.
A class counts as having Parameters with an Attributes section (a result
object); a class needs no Returns.
"""
import importlib
import inspect
import pkgutil
import sys

import zfl_analysis

SKIP = ("zfl_analysis.paper", "zfl_analysis.cli", "zfl_analysis.__main__")


def modules():
    yield zfl_analysis
    for info in pkgutil.walk_packages(zfl_analysis.__path__, "zfl_analysis."):
        name = info.name
        if name.startswith(SKIP) or any(p.startswith("_")
                                        for p in name.split(".")[1:]):
            continue
        yield importlib.import_module(name)


def public_objects():
    seen = {}
    for mod in modules():
        names = getattr(mod, "__all__", None)
        if names is None:
            names = [n for n in vars(mod) if not n.startswith("_")]
        for n in names:
            obj = getattr(mod, n, None)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", "") != mod.__name__:
                continue
            seen[f"{mod.__name__}.{n}"] = obj
    return seen


def sections(obj):
    doc = inspect.getdoc(obj) or ""
    has = lambda s: f"\n{s}\n" + "-" * len(s) in "\n" + doc
    takes = True
    try:
        sig = inspect.signature(obj)
        takes = any(p.name not in ("self", "cls") for p in
                    sig.parameters.values())
    except (TypeError, ValueError):
        pass
    returns = inspect.isclass(obj) or has("Returns") or has("Yields")
    # a class documents its fields as Parameters or (a result) Attributes
    params = has("Parameters") or not takes or (inspect.isclass(obj)
                                                and has("Attributes"))
    return {"doc": bool(doc), "params": params,
            "returns": returns,
            "examples": has("Examples") and ">>>" in doc}


def main(argv):
    objs = public_objects()
    counts = {"doc": 0, "params": 0, "returns": 0, "examples": 0, "all": 0}
    missing = []
    for name, obj in objs.items():
        s = sections(obj)
        for k, v in s.items():
            counts[k] += v
        full = all(s.values())
        counts["all"] += full
        if not full:
            missing.append((name, [k for k, v in s.items() if not v]))
    n = len(objs)
    print(f"{n} public functions and classes in the library layer: "
          f"docstring {counts['doc']}, Parameters {counts['params']}, "
          f"Returns {counts['returns']}, Examples {counts['examples']}, "
          f"all four {counts['all']}")
    if "--list" in argv:
        for name, what in missing:
            print(f"  {name}: no {', '.join(what)}")


if __name__ == "__main__":
    main(sys.argv[1:])
