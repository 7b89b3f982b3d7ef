"""Write tests/data/rosco/DISCON_NREL5MW.IN: the NREL 5 MW deck's ROSCO parameter file (written
for ROSCO 2.0 in 2020, tests/data/nrel5mw-openfast/5MW_Baseline/DISCON.IN) brought to the
inputs ROSCO 2.10 requires, for the DISCON interface test with the ``rosco`` wheel.

Changes, each listed in the file's header: WE_Mode 2 -> 0 (the extended Kalman filter wind
estimate -> the one-second filtered hub wind, which flexrotor passes in record 27); the two
parameters ROSCO 2.10 requires that the old file lacks, F_WECornerFreq 0.20944 rad/s and
F_VSRefSpdCornerFreq 0.283 rad/s (the values of ROSCO's own example files); PerfFileName
relative to the new file. Everything else is the deck's, byte for byte; parameters the old
file lacks take ROSCO's defaults (all added control modes off).

    python tools/rosco_discon.py
"""
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SOURCE = REPO / "tests" / "data" / "nrel5mw-openfast" / "5MW_Baseline" / "DISCON.IN"
TARGET = REPO / "tests" / "data" / "rosco" / "DISCON_NREL5MW.IN"
CHANGES = {"WE_Mode": "0",
           "PerfFileName": '"../nrel5mw-openfast/5MW_Baseline/Cp_Ct_Cq.NREL5MW.txt"'}
ADDED = {"F_WECornerFreq": "0.20944", "F_VSRefSpdCornerFreq": "0.28300"}


def main():
    lines = []
    for line in SOURCE.read_text().splitlines():
        m = re.match(r"^(\S.*?)\s+!\s*(\w+)", line)
        if m and m.group(2) in CHANGES:
            line = f"{CHANGES[m.group(2)]:<20}! {m.group(2)} (flexrotor: was {m.group(1)})"
        lines.append(line)
    head = ["! flexrotor: the NREL 5 MW deck's DISCON.IN brought to ROSCO 2.10 by "
            "tools/rosco_discon.py",
            *(f"! flexrotor: changed {k} to {v}" for k, v in CHANGES.items()),
            *(f"! flexrotor: added {k} = {v}" for k, v in ADDED.items())]
    tail = [f"{v:<20}! {k}  (flexrotor: added for ROSCO 2.10)" for k, v in ADDED.items()]
    TARGET.parent.mkdir(parents=True, exist_ok=True)
    TARGET.write_text("\n".join(head + lines + tail) + "\n")
    print(f"wrote {TARGET}")


if __name__ == "__main__":
    main()
