"""The condition indicators' names and meanings: facts the parameter schema needs (a WARN
and an ERROR threshold per indicator) and the analysis computes (analysis/indicators.py).
Here, at the bottom, so that the model imports nothing from the analysis."""

from __future__ import annotations

# Every indicator, in the order of the CSV columns and of gear/indicators.
INDICATORS = ("rms", "kurtosis", "crest_factor", "peak_to_peak", "fm0", "fm4", "m6a", "m8a",
              "na4", "nb4", "er", "ser", "env_shaft1", "env_shaft2",
              "raw_rms", "raw_kurtosis", "raw_crest_factor", "raw_peak_to_peak",
              "bpfo", "bpfi", "bsf", "ftf", "velocity_rms_mm_s")
# What each measures, for the docs, the CSV header comment and diagnostic statuses.
MEANING = {
    "rms": "RMS of the synchronous average",
    "kurtosis": "kurtosis of the synchronous average",
    "crest_factor": "peak over RMS of the synchronous average",
    "peak_to_peak": "peak to peak of the synchronous average",
    "fm0": "peak to peak of the average over the sum of its mesh harmonics' amplitudes",
    "fm4": "kurtosis of the difference signal",
    "m6a": "sixth normalised moment of the difference signal",
    "m8a": "eighth normalised moment of the difference signal",
    "na4": "fourth moment of the residual over the baseline residual variance squared",
    "nb4": "fourth moment of the mesh-band envelope over its baseline variance squared",
    "er": "energy ratio: RMS of the difference over RMS of the regular signal",
    "ser": "sideband energy ratio around the first mesh harmonic",
    "env_shaft1": "envelope spectrum of the mesh band at shaft 1's order",
    "env_shaft2": "envelope spectrum of the mesh band at shaft 2's order",
    "raw_rms": "RMS of the raw window",
    "raw_kurtosis": "kurtosis of the raw window",
    "raw_crest_factor": "peak over RMS of the raw window",
    "raw_peak_to_peak": "peak to peak of the raw window",
    "bpfo": "squared envelope spectrum of the shaft's bearing band at BPFO, over the squared "
            "envelope's mean (degree of cyclostationarity)",
    "bpfi": "the same at BPFI with its shaft-rate sidebands",
    "bsf": "the same at BSF or 2 BSF, the larger",
    "ftf": "the same at FTF",
    "velocity_rms_mm_s": "RMS of the raw window's velocity over ISO 20816-3's band (10-1000 Hz; "
                         "2-1000 Hz below 600 rpm), mm/s; its zone is iso_zone",
}
# ISO 20816-3's zone boundaries A/B, B/C, C/D of velocity_rms_mm_s for group 2 machines
# (15-300 kW): the defaults of iso_zone_*_mm_s, and analysis/severity.py's.
ISO_GROUP2_RIGID_MM_S = (1.4, 2.8, 4.5)
ISO_GROUP2_FLEXIBLE_MM_S = (2.3, 4.5, 7.1)
# The bearing fault each bearing indicator points to, for the statuses.
BEARING_FAULTS = {"bpfo": "outer race", "bpfi": "inner race", "bsf": "rolling element",
                  "ftf": "cage"}

__all__ = ["BEARING_FAULTS", "INDICATORS", "ISO_GROUP2_FLEXIBLE_MM_S", "ISO_GROUP2_RIGID_MM_S",
           "MEANING"]
