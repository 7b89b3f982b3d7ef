"""Convert the Sandia CACTUS NACA 0015/0018/0021 polars (../shared/data/vawt_polars) into the
project's polar-set format: turbines/data/airfoils/naca00xx/{index.csv, re_*.csv}.

Run from the repository root: python tools/derive_vawt_polars.py [SHARED_POLAR_DIR]
"""
import shutil
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from aero.polars import read_cactus
from turbines.definition import schema
from turbines.definition.tables import write_table

SRC = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared/data/vawt_polars"
OUT = ROOT / "turbines/data/airfoils"


def main():
    for name in ("NACA_0015", "NACA_0018", "NACA_0021"):
        folder = OUT / name.lower().replace("_", "")
        rows = []
        for t in read_cactus(SRC / f"{name}.dat"):
            tag = f"re_{int(round(t.reynolds))}"
            df = pd.DataFrame({"alpha_deg": np.round(np.degrees(t.alpha), 6), "cl": t.cl,
                               "cd": t.cd, "cm": t.cm})
            write_table(df, folder / f"{tag}.csv", schema.POLAR,
                        header=f"{name} (Sheldahl & Klimas, SAND80-2114) at Re {t.reynolds:g}; "
                               "from Sandia CACTUS, BSD-3-Clause, see PROVENANCE.md")
            rows.append({"name": f"{name.lower()}_{tag}", "file": f"{tag}.csv",
                         "rel_thickness_pct": t.rel_thickness_pct, "reynolds": t.reynolds})
        write_table(pd.DataFrame(rows), folder / "index.csv", schema.POLAR_INDEX,
                    header=f"{name}: one table per Reynolds number")
    shutil.copy(SRC / "LICENSE_CACTUS_BSD3.txt", OUT / "LICENSE_CACTUS_BSD3.txt")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
