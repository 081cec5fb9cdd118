"""pyfuzzylite's FIS importer on our exported Table 1: does it read the file
and evaluate it as we do?

Runs inside ``benchmarks/.venv-fuzzylite`` (pyfuzzylite pins numpy<2), never
in the project's environment; ``run.py`` writes ``zfl.fuzzy.write_fis(
zfl.fuzzy_map("fl1"))`` and the observations, then calls this script:

    python fuzzylite_fis.py --fis table1.fis --batch X.npy --out Y.npy

``X`` holds (D [m], phi_e [deg]) rows, the FIS's own units; ``Y`` gets
pyfuzzylite's (v, omega) for each row. It prints one JSON object with the
fuzzylite version and how the engine was read (type, rule count). It
imports neither zfl_analysis nor anything outside the standard library,
numpy and fuzzylite.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fis", required=True)
    ap.add_argument("--batch", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    import fuzzylite as fl

    importer = getattr(fl, "FisImporter", None)
    if importer is None:
        # pyfuzzylite 8 ships only its own FLL importer (the FIS importer
        # is in the C++ fuzzylite and jfuzzylite)
        raise SystemExit(
            f"pyfuzzylite {getattr(fl, '__version__', '?')} has no FisImporter"
            " (importers: " + ", ".join(n for n in dir(fl) if n.endswith("Importer"))
            + ")")
    engine = importer().from_string(Path(args.fis).read_text())
    X = np.load(args.batch)
    names_in = [v.name for v in engine.input_variables]
    names_out = [v.name for v in engine.output_variables]
    Y = np.empty((len(X), len(names_out)))
    for i, row in enumerate(X):
        for name, value in zip(names_in, row):
            engine.input_variable(name).value = float(value)
        engine.process()
        for k, name in enumerate(names_out):
            Y[i, k] = float(np.asarray(engine.output_variable(name).value).reshape(-1)[0])
    np.save(args.out, Y)
    print(json.dumps({"fuzzylite_version": getattr(fl, "__version__", "?"),
                      "inputs": names_in, "outputs": names_out,
                      "n_rules": sum(len(b.rules) for b in engine.rule_blocks),
                      "n": int(len(X))}))


if __name__ == "__main__":
    main()
