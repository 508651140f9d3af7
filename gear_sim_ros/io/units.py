"""What a measurement file says its channel's samples are: the unit it declares, read.

A TDMS channel's ``unit_string``, a UFF 58 set's ordinate label, a CSV's units row or a
``[unit]`` in its column name say what the samples are. An import that trusted ``--units``'
default instead would read m/s^2 as g (9.8 times too large) or a velocity channel as an
acceleration without a word, so the declared unit is read: an acceleration or a voltage is
taken (``mV`` as V times 1e-3), and anything else is named for what it is (a velocity, a
pressure, ...) so that the import can refuse the wrong channel.
"""

from __future__ import annotations

from dataclasses import dataclass

# the declared unit, lower case and without blanks -> (the import's --units, factor)
_ACCELERATION = {
    "g": ("g", 1.0), "gn": ("g", 1.0), "g0": ("g", 1.0), "g's": ("g", 1.0),
    "m/s^2": ("m/s2", 1.0), "m/s2": ("m/s2", 1.0), "m/s²": ("m/s2", 1.0),
    "m/s**2": ("m/s2", 1.0), "ms^-2": ("m/s2", 1.0), "m/sec^2": ("m/s2", 1.0),
    "m/s/s": ("m/s2", 1.0), "ms-2": ("m/s2", 1.0),
    "mm/s^2": ("mm/s2", 1.0), "mm/s2": ("mm/s2", 1.0), "mm/s²": ("mm/s2", 1.0),
    "v": ("V", 1.0), "volt": ("V", 1.0), "volts": ("V", 1.0), "mv": ("V", 1e-3),
}
# units that are some other quantity: a channel in them is not the accelerometer's
_OTHER = {
    "a velocity": ("m/s", "mm/s", "in/s", "ips", "um/s", "µm/s", "μm/s"),
    "a displacement": ("m", "mm", "um", "µm", "μm", "mil", "mils", "in"),
    "a pressure": ("pa", "kpa", "mpa", "bar", "mbar", "psi", "dbspl"),
    "a speed": ("rpm", "1/min", "r/min", "hz", "rad/s"),
    "a temperature": ("°c", "degc", "c", "k", "°f", "degf"),
    "a force": ("n", "kn", "lbf"),
    "a current": ("a", "ma"),
    "a time": ("s", "sec", "ms", "us", "µs", "μs"),
}
UNDECLARED = ("", "full scale")
# a speed's declared unit -> rpm per unit: a logger's speed column in Hz is 60 times its rpm
_TO_RPM = {"rpm": 1.0, "1/min": 1.0, "r/min": 1.0, "min^-1": 1.0, "u/min": 1.0,
           "hz": 60.0, "rev/s": 60.0, "1/s": 60.0, "rad/s": 30.0 / 3.141592653589793}


@dataclass(frozen=True)
class Declared:
    """A file's declared unit, read."""

    text: str                    # as the file states it
    units: str | None            # the import's --units it means, None if none
    factor: float = 1.0          # the samples times this are in ``units``
    quantity: str = ""           # what it is when not an acceleration: "a velocity", ...

    @property
    def stated(self) -> bool:
        return self.text.strip().lower() not in UNDECLARED


def declared(text: str) -> Declared:
    """What the unit ``text`` a file declares for a channel means."""
    key = "".join(text.split()).lower()
    if key in _ACCELERATION:
        units, factor = _ACCELERATION[key]
        return Declared(text, units, factor, "an acceleration" if units != "V" else "a voltage")
    for quantity, words in _OTHER.items():
        if key in words:
            return Declared(text, None, 1.0, quantity)
    return Declared(text, None, 1.0, "")


def rpm_per_unit(text: str) -> float | None:
    """rpm per unit of a speed channel the file declares in ``text`` (1 where it declares
    none); None when ``text`` is no unit of speed."""
    key = "".join(text.split()).lower()
    if key in UNDECLARED:
        return 1.0
    return _TO_RPM.get(key)


# a time column's declared unit -> seconds per unit; a rate field's -> Hz per unit
_SECONDS = {"s": 1.0, "sec": 1.0, "seconds": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "μs": 1e-6,
            "min": 60.0}
_HERTZ = {"hz": 1.0, "1/s": 1.0, "khz": 1e3, "s/s": 1.0, "sa/s": 1.0}


def time_per_unit(text: str, scalar: bool) -> float | None:
    """For --fs FIELD: seconds per unit of a column of times the file declares in
    ``text`` (a logger's ``time [ms]``), or, for a single number (``scalar``), Hz per unit
    of a rate (``fs [kHz]``); 1 where it declares none, None where ``text`` is neither."""
    key = "".join(text.split()).lower()
    if key in UNDECLARED:
        return 1.0
    return (_HERTZ if scalar else _SECONDS).get(key)
