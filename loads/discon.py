"""The Bladed-style DISCON controller interface: a shared library (ROSCO's ``libdiscon.so``,
the DTU or a vendor controller) called each controller step with the float32 ``avrSWAP``
array, as Bladed and OpenFAST's ServoDyn call it.

``void DISCON(float *avrSWAP, int *aviFAIL, char *accINFILE, char *avcOUTNAME, char *avcMSG)``;
records (1-based, Bladed User Manual, DLL interface): 1 status (0 first call, 1 running, -1
last), 2 time [s], 3 communication interval [s], 4/33/34 blade pitch [rad], 5 fine pitch
[rad], 10 pitch actuator type (0 position), 14 shaft power [W], 15 electrical power [W], 20
generator speed [rad/s], 21 rotor speed [rad/s], 23 generator torque [N m], 24 yaw error [rad],
27 hub wind speed [m/s], 28 collective pitch (0), 30-32 blade root out-of-plane moments
[N m], 49 message length, 50 INFILE length (with its NUL), 51 OUTNAME length, 53/54 tower-top
fore-aft / side-side acceleration [m/s^2], 60 rotor azimuth [rad], 61 number of blades;
returned: 45 collective pitch demand [rad] (42-44 per blade), 47 generator torque demand
[N m] on the generator (high-speed) shaft, 35 generator contactor. The generator side is the
rotor side times the gearbox ratio; losses are the definition's efficiency.
"""
from __future__ import annotations

import ctypes
import importlib.util
from pathlib import Path

import numpy as np

from turbines.errors import DefinitionError, RunError

from .config import ControllerConfig
from .controller import Controller

#: length of the exchange array (ROSCO writes logging records past 1000)
SWAP_SIZE = 10000
MESSAGE_LENGTH = 1024


def rosco_library() -> Path | None:
    """The ``libdiscon`` of an installed ``rosco`` wheel (found without importing it), or
    None."""
    spec = importlib.util.find_spec("rosco")
    if spec is None or not spec.submodule_search_locations:
        return None
    for folder in spec.submodule_search_locations:
        for name in ("libdiscon.so", "libdiscon.dylib", "libdiscon.dll"):
            p = Path(folder) / "lib" / name
            if p.is_file():
                return p
    return None


class DisconController(Controller):
    """A DISCON library as the controller of a free rotor (module docstring). ``control``
    gives the library and its parameter file; ``defn`` the gearbox, efficiency and blade
    count; the run starts at rotor speed ``omega0`` [rad/s] and pitch ``pitch0_deg``."""

    def __init__(self, control: ControllerConfig, defn, omega0: float, pitch0_deg: float):
        op = defn.operation
        super().__init__(pitch0_deg, omega0, op.efficiency, control)
        lib = Path(control.library)
        if not lib.is_file():
            raise DefinitionError("controller library not found", None,
                                  "drive.control.library", str(lib))
        try:
            self._dll = ctypes.CDLL(str(lib.resolve()))
            self._call = self._dll.DISCON
        except (OSError, AttributeError) as exc:
            raise DefinitionError(f"not a DISCON library: {exc}", None,
                                  "drive.control.library", str(lib)) from None
        self._call.argtypes = [ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_int),
                               ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p]
        self._call.restype = None
        infile = control.parameter_file or ""
        if infile and not Path(infile).is_file():
            raise DefinitionError("controller parameter file not found", None,
                                  "drive.control.parameter_file", infile)
        self._infile = str(Path(infile).resolve()).encode() + b"\0" if infile else b"\0"
        self._outname = b"flexrotor_discon\0"
        self._swap = (ctypes.c_float * SWAP_SIZE)()
        self._fail = ctypes.c_int(0)
        self._msg = ctypes.create_string_buffer(MESSAGE_LENGTH)
        self.gearbox = defn.drivetrain.gearbox_ratio if defn.drivetrain is not None else 1.0
        self.n_blades = defn.layout.blade_count
        self.fine_pitch = np.radians(op.fine_pitch_deg or 0.0)
        self.calls = 0
        self.message = ""

    def compute(self, meas: dict, dt: float) -> tuple[float, float]:
        s, N, eta = self._swap, self.gearbox, self.efficiency
        omega, q = meas["rotor_speed"], meas["generator_torque"]
        pitch = np.radians(meas["pitch_deg"])
        values = {1: 0.0 if self.calls == 0 else 1.0, 2: meas["time"], 3: dt, 4: pitch,
                  5: self.fine_pitch, 10: 0.0, 14: q * omega, 15: eta * q * omega,
                  20: N * omega, 21: omega, 23: q / N, 24: 0.0, 27: meas["wind"], 28: 0.0,
                  30: 0.0, 31: 0.0, 32: 0.0, 33: pitch, 34: pitch,
                  49: float(MESSAGE_LENGTH), 50: float(len(self._infile)),
                  51: float(len(self._outname)), 53: 0.0, 54: 0.0, 60: 0.0,
                  61: float(self.n_blades), 62: 0.0}
        for k, v in values.items():
            s[k - 1] = v
        self._call(s, ctypes.byref(self._fail), self._infile, self._outname, self._msg)
        self.calls += 1
        self.message = self._msg.value.decode(errors="replace").strip()
        if self._fail.value < 0:
            raise RunError(f"the DISCON controller failed at t = {meas['time']:.3f} s: "
                               f"{self.message or 'no message'}")
        self.region = 0.0
        return N * float(s[46]), float(np.degrees(s[44]))
