"""The library of candidate physics: each a scenario effect with parameters, bounds, a
starting scan and a signature (docs/diagnosis.md, signature table) that puts it on the shortlist.

A candidate never touches code: it edits the scenario with
:meth:`~trainbridge.scenario.loader.Scenario.with_effect`, so every calibrated hypothesis
is a runnable scenario.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..scenario import Scenario

#: the harmonic irregularity candidate: wavelengths up to 25 m (the D1 band of longitudinal
#: level, 3-25 m, of EN 13848-1 track geometry quality) and amplitudes up to 10 mm — a longer or larger
#: wave would be a track fault, and without these bounds a long, large wave (35 mm at 34 m
#: in a generated case) rocks the car bodies at their bounce frequency and soaks up
#: vehicle-model error [m]
IRREGULARITY_MAX_AMPLITUDE_M = 0.010

#: the track irregularity of unknown shape (candidate ``track_profile``): a Fourier series of
#: period W = bridge length + 2 × this margin [m] (the profile the wheels meet on the span and
#: just before it), wavelengths W/k down to the shortest below [m] (the 3-25 m D1 band of
#: EN 13848-1 from its lower end), at most PROFILE_MAX_HARMONICS terms [-]
PROFILE_MARGIN_M = 5.0
PROFILE_MIN_WAVELENGTH_M = 3.0
PROFILE_MAX_HARMONICS = 16


def profile_wavelengths_m(length_m: float) -> np.ndarray:
    """Wavelengths [m] of the unknown-shape profile's Fourier basis on a bridge of length
    ``length_m`` [m]: W/k, k = 1 … min(⌊W/λ_min⌋, max), W = length + 2·margin."""
    w = float(length_m) + 2 * PROFILE_MARGIN_M
    n = int(min(np.floor(w / PROFILE_MIN_WAVELENGTH_M), PROFILE_MAX_HARMONICS))
    return w / np.arange(1, n + 1)


#: pulse duration the wheel-impact candidate assumes [s]: below f_cut (≤ 30 Hz) the bridge
#: responds to the impulse F·τ/2 alone (a 2 ms haversine passes 99.99 % of it at 30 Hz), so
#: the force is calibrated at this duration and ``impulse_N_s`` is what is identified
IMPACT_DURATION_S = 0.002
#: upper bound of the calibrated impact force [N] (about 5 times a 20 t axle's static load)
IMPACT_MAX_FORCE_N = 1.0e6

#: starting zone length of the stiffness-loss candidate, and its bounds, as fractions of the
#: bridge length [-] (the length is calibrated with the centre and the fraction)
ZONE_FRACTION = 0.2
ZONE_FRACTION_BOUNDS = (0.08, 0.45)


@dataclass(frozen=True)
class Param:
    """One calibrated parameter: name (with unit), bounds, start, and whether it is fitted
    in log10 (the bounds and start are then in log10 too)."""

    name: str
    lo: float
    hi: float
    x0: float
    log: bool = False

    def value(self, x: float) -> float:
        return float(10.0**x) if self.log else float(x)


@dataclass(frozen=True)
class Candidate:
    """A candidate effect.

    Attributes
    ----------
    key : unique name, e.g. ``"stiffness_loss"`` or ``"sensor_gain:w_mid_m"``.
    kind : the scenario effect kind it edits.
    params : calibrated parameters.
    scan : values of the first parameter tried before the local fit (in fit coordinates).
    method : "lsq" (least squares by simulation), "gain" (closed form), "harmonic" (variable
        projection over the wavelength), "flat" (phase of the impact comb by cross-correlation,
        then least squares), "switch" (no continuous parameter).
    signature : what it looks like in the data (for the report).
    sensor : the sensor of sensor_gain / sensor_offset.
    """

    key: str
    kind: str
    params: tuple = ()
    scan: tuple = ()
    method: str = "lsq"
    signature: str = ""
    sensor: str = ""
    n_params: int = field(default=-1)

    @property
    def k(self) -> int:
        """Number of parameters counted in the selection criterion (a switch counts 1)."""
        return self.n_params if self.n_params >= 0 else max(len(self.params), 1)


@dataclass(frozen=True)
class Context:
    """What the library needs to know about the nominal model."""

    length_m: float
    EI_N_m2: float
    mass_per_length_kg_per_m: float
    speed_m_per_s: float
    sensors: tuple
    dynamic_cars: bool
    vbi_disabled: bool
    switchable_presets: bool
    wheel_radius_m: float
    nominal_damping: float
    fe_model: bool = False
    ballasted_track: bool = False
    #: the nominal already says how the rail joins the deck ends (an enabled track_transition)
    track_transition: bool = False

    @classmethod
    def of(cls, sc: Scenario) -> "Context":
        b = sc["bridge"]
        cars = sc["train"]["cars"]
        vbi = sc["effects"].get("vehicle_bridge_interaction") or []
        disabled = any(not e["enabled"] for e in vbi) and not any(e["enabled"] for e in vbi)
        dyn = any(c["model"] in ("sprung_mass", "planar_car") for c in cars)
        switchable = False
        radius = 0.46
        for c in cars:
            if c["model"] == "moving_force" and c["preset"]:
                from ..vehicles import resolve_vehicle_preset

                p = resolve_vehicle_preset(c["preset"], sc.base_dir)
                if p.get("kind") != "axle_loads":
                    switchable = True
                    radius = p["geometry"]["wheel_radius_m"]
            elif c["model"] == "sprung_mass":
                radius = c["wheel_radius_m"]
            elif c["model"] == "planar_car":
                from ..vehicles import resolve_vehicle_preset

                radius = resolve_vehicle_preset(c["preset"], sc.base_dir)["geometry"]["wheel_radius_m"]
        damp = sc.effects("damping")
        return cls(sc.total_length_m, b["youngs_modulus_Pa"] * b["second_moment_m4"], b["mass_per_length_kg_per_m"],
                   sc["train"]["speed_m_per_s"], tuple(s["name"] for s in sc["sensors"]),
                   dyn and not disabled, disabled, switchable, float(radius),
                   float(damp[0]["ratio"]) if damp else 0.0, bool(b.get("fe_model")), bool(sc.effects("ballasted_track")),
                   bool(sc.effects("track_transition")))


#: starting length and bounds [m] of the rail's run-on over the bearing lines that the
#: elastic-bearing candidate calibrates with the bearing stiffness when the wheels are dynamic
#: (below RAIL_TRANSITION_MIN_M the rail steps at the joint, as with no transition)
RAIL_TRANSITION_START_M = 1.0
RAIL_TRANSITION_BOUNDS_M = (0.0, 6.0)
RAIL_TRANSITION_MIN_M = 0.1


def bearing_joint_params(ctx: Context) -> tuple:
    """The elastic-bearing candidate's second parameter, ``rail_transition_m``, where the wheels
    are dynamic and the nominal does not already say how the rail joins the deck (a beam
    bridge on a rigid approach without track_transition): an elastic bearing settles by
    P/k under each axle (0.46 mm for 55 kN on 1.2e8 N/m), which a rigid approach turns into a
    step the wheels strike at every joint crossing, while a real rail, continuous over the
    joint on its elastic foundation, bends through it over a few 1/β (Hetényi M. (1946) Beams
    on Elastic Foundation, ch. 2).  Measured on a recording of the independent simulator
    (bench/independent_planar_fe.py, bearings 1.2e8 N/m, 170 km/h): bearings alone lowered
    the static channels' misfit 5-10x and raised the accelerometer's 3.3x above the nominal
    (RSS 99 -> 134 in all), the same bearings with a 1 m transition gave RSS 11 [-]."""
    if ctx.dynamic_cars and not ctx.fe_model and not ctx.ballasted_track and not ctx.track_transition:
        return (Param("rail_transition_m", *RAIL_TRANSITION_BOUNDS_M, RAIL_TRANSITION_START_M),)
    return ()


def library(ctx: Context) -> dict[str, Candidate]:
    """Every candidate the diagnosis knows, for the nominal model described by ``ctx``."""
    L, EI, m = ctx.length_m, ctx.EI_N_m2, ctx.mass_per_length_kg_per_m
    zl = ZONE_FRACTION * L
    kb = np.log10(48 * EI / L**3)
    kr = np.log10(EI / L)
    joint = bearing_joint_params(ctx)
    lib = {
        "stiffness_loss": Candidate(
            "stiffness_loss", "stiffness_loss",
            (Param("centre_m", 0.5 * zl, L - 0.5 * zl, 0.5 * L), Param("fraction", 0.0, 0.8, 0.25),
             Param("length_m", ZONE_FRACTION_BOUNDS[0] * L, ZONE_FRACTION_BOUNDS[1] * L, zl)),
            tuple(np.linspace(0.5 * zl, L - 0.5 * zl, 7)),
            signature="statics change locally: strains near the zone rise more than elsewhere; small drop of f1"),
        "elastic_bearings": Candidate(
            "elastic_bearings", "elastic_bearings",
            (Param("stiffness_N_per_m", kb - 1.0, kb + 3.0, kb + 1.0, log=True),) + joint,
            tuple(kb + np.arange(-0.75, 3.0, 0.5)),
            signature="deflections rise everywhere, strains less; f1 drops"
                      + ("; the rail over the bearing lines calibrated with it (rail_transition_m)" if joint else "")),
        "rotational_restraint": Candidate(
            "rotational_restraint", "rotational_restraint", (Param("stiffness_N_m_per_rad", kr - 2.0, kr + 2.0, kr, log=True),),
            tuple(kr + np.arange(-1.75, 2.0, 0.5)),
            signature="deflections and mid-span strains drop, strains near the supports change sign earlier; f1 rises"),
        "added_mass": Candidate(
            "added_mass", "added_mass", (Param("mass_per_length_kg_per_m", 0.0, 0.6 * m, 0.1 * m),),
            tuple(m * np.array([0.05, 0.15, 0.3, 0.45])),
            signature="statics unchanged; all frequencies scale by sqrt(m/m')"),
        "damping": Candidate(
            "damping", "damping", (Param("ratio", np.log10(0.002), np.log10(0.15), np.log10(max(ctx.nominal_damping, 0.005)), log=True),),
            tuple(np.log10([0.005, 0.015, 0.04, 0.09])),
            signature="free-decay envelope and resonance build-up change; statics unchanged"),
        "ballast_load_spreading": Candidate(
            "ballast_load_spreading", "ballast_load_spreading", (Param("length_m", 0.1, 6.0, 1.0),), (0.5, 2.0, 4.0),
            signature="axle peaks smoothed in local strains; high-frequency axle comb attenuated"),
        "track_transition": Candidate(
            "track_transition", "track_transition", (Param("length_m", 0.5, 12.0, 3.0),), (1.0, 3.0, 7.0),
            signature="the rail runs on over the bridge ends: at entry and exit the kink is smoothed (less high-mode "
                      "response as each axle crosses a joint) and a load on the approach lifts the span before it arrives"),
        "speed_change": Candidate(
            "speed_change", "speed_change",
            (Param("acceleration_m_per_s2", -2.0, 2.0, 0.0), Param("speed_m_per_s", 0.9 * ctx.speed_m_per_s, 1.1 * ctx.speed_m_per_s, ctx.speed_m_per_s)),
            (-0.8, -0.3, 0.3, 0.8),
            signature="a time stretch that grows during the passage: early axles fit, late ones lead or lag"),
        "vehicle_bridge_interaction": Candidate(
            "vehicle_bridge_interaction", "vehicle_bridge_interaction", (), (), method="switch", n_params=1,
            signature="sprung vehicles against moving forces: modal peak lower and build-up smaller while the train is on the span"),
    }
    lib["speed"] = Candidate("speed", "speed", (Param("speed_m_per_s", 0.92 * ctx.speed_m_per_s, 1.08 * ctx.speed_m_per_s, ctx.speed_m_per_s),),
                             (), signature="(alignment) constant train speed, refitted with every hypothesis", n_params=0)
    if ctx.dynamic_cars:
        lib["track_irregularity"] = Candidate(
            "track_irregularity", "track_irregularity",
            (Param("wavelength_m", np.log10(2.0), np.log10(25.0), np.log10(8.0), log=True),
             Param("amplitude_m", 0.0, IRREGULARITY_MAX_AMPLITUDE_M, 1e-3)),
            tuple(np.log10([2.5, 3.5, 5.0, 7.0, 10.0, 14.0, 20.0])), method="harmonic", n_params=3,
            signature="random or periodic excitation at f = v/λ, larger in accelerations, only while the train is on the span")
        n_prof = len(profile_wavelengths_m(L))
        lib["track_profile"] = Candidate(
            "track_profile", "track_irregularity", (), (), method="profile", n_params=2 * n_prof,
            signature="excitation of unknown shape under every wheel while the train is on the span (a random "
                      f"profile: {n_prof} harmonics of the span's Fourier series, fitted by regularised least squares)")
        circ = 2 * np.pi * ctx.wheel_radius_m
        lib["wheel_flat"] = Candidate(
            "wheel_flat", "wheel_flat", (Param("phase_m", 0.0, circ, 0.0), Param("depth_m", -4.0, np.log10(5e-3), -3.0, log=True)),
            (), method="flat",
            signature="periodic spikes of one axle, period πD/v; comb at v/(πD)")
    if not ctx.dynamic_cars:
        circ = 2 * np.pi * ctx.wheel_radius_m
        lib["wheel_impact"] = Candidate(
            "wheel_impact", "wheel_impact",
            (Param("phase_m", 0.0, circ, 0.0), Param("force_N", 3.0, np.log10(IMPACT_MAX_FORCE_N), np.log10(2e4), log=True)),
            (), method="flat",
            signature="periodic pulses of one axle's load, period 2πR/v; comb at v/(2πR) in the accelerations "
                      f"(force at an assumed {1e3 * IMPACT_DURATION_S:.0f} ms pulse: the band sees its impulse F·τ/2)")
    for s in ctx.sensors:
        lib[f"sensor_gain:{s}"] = Candidate(f"sensor_gain:{s}", "sensor_gain", (Param("gain", 0.2, 5.0, 1.0),), (),
                                            method="gain", sensor=s, signature=f"{s} alone is scaled uniformly against the others")
    return lib


def applicable(c: Candidate, ctx: Context) -> bool:
    """Whether the candidate can change the prediction of this nominal model."""
    if c.kind == "vehicle_bridge_interaction":
        return ctx.vbi_disabled or ctx.switchable_presets or ctx.dynamic_cars
    if c.kind in ("track_irregularity", "wheel_flat"):
        return ctx.dynamic_cars
    if c.kind == "wheel_impact":
        return not ctx.dynamic_cars
    if c.kind == "track_transition":   # FE models set bridge.fe_track_transition_m; a ballasted track has its rails
        return not ctx.fe_model and not ctx.ballasted_track
    return True


def apply(sc: Scenario, c: Candidate, values: dict, ctx: Context) -> Scenario:
    """``sc`` with candidate ``c`` at parameter ``values`` (physical units) added."""
    L = ctx.length_m
    if c.kind == "stiffness_loss":
        zl = float(values.get("length_m", ZONE_FRACTION * L))
        x0 = float(np.clip(values["centre_m"] - 0.5 * zl, 0.0, L - zl))
        return sc.with_effect("stiffness_loss", {"x_start_m": x0, "x_end_m": x0 + zl, "fraction": values["fraction"],
                                                 "label": "diagnosis"}, replace=False)
    if c.kind == "elastic_bearings":
        out = sc.with_effect("elastic_bearings", {"stiffness_N_per_m": values["stiffness_N_per_m"], "label": "diagnosis"})
        if values.get("rail_transition_m", 0.0) >= RAIL_TRANSITION_MIN_M:
            out = out.with_effect("track_transition", {"length_m": values["rail_transition_m"],
                                                       "label": "diagnosis: the rail over the elastic bearings"})
        return out
    if c.kind == "rotational_restraint":
        return sc.with_effect("rotational_restraint", {"stiffness_N_m_per_rad": values["stiffness_N_m_per_rad"], "label": "diagnosis"})
    if c.kind == "added_mass":
        return sc.with_effect("added_mass", {"mass_per_length_kg_per_m": values["mass_per_length_kg_per_m"], "label": "diagnosis"},
                              replace=False)
    if c.kind == "damping":
        old = sc.effects("damping")
        base = {"kind": old[0]["kind"], "modes": old[0]["modes"]} if old else {"kind": "rayleigh", "modes": [1, 2]}
        return sc.with_effect("damping", {**base, "ratio": values["ratio"], "label": "diagnosis"})
    if c.kind == "ballast_load_spreading":
        return sc.with_effect("ballast_load_spreading", {"length_m": values["length_m"], "label": "diagnosis"})
    if c.kind == "track_transition":
        return sc.with_effect("track_transition", {"length_m": values["length_m"], "label": "diagnosis"})
    if c.kind == "speed_change":
        out = sc.with_effect("speed_change", {"acceleration_m_per_s2": values["acceleration_m_per_s2"], "label": "diagnosis"})
        return out.with_value("train.speed_m_per_s", values["speed_m_per_s"]) if "speed_m_per_s" in values else out
    if c.kind == "track_irregularity" and c.method == "profile":
        for lam, amp, phase in values["harmonics"]:
            sc = sc.with_effect("track_irregularity", {"source": "harmonic", "amplitude_m": float(amp), "wavelength_m": float(lam),
                                                       "phase_rad": float(phase), "label": "diagnosis profile"}, replace=False)
        return sc
    if c.kind == "track_irregularity":
        return sc.with_effect("track_irregularity", {"source": "harmonic", "amplitude_m": values["amplitude_m"],
                                                     "wavelength_m": values["wavelength_m"], "phase_rad": values.get("phase_rad", 0.0),
                                                     "label": "diagnosis"}, replace=False)
    if c.kind == "wheel_flat":
        circ = 2 * np.pi * ctx.wheel_radius_m
        return sc.with_effect("wheel_flat", {"car": 1, "wheelset": 1, "depth_m": values["depth_m"], "phase_m": values["phase_m"] % circ,
                                             "wheel_radius_m": ctx.wheel_radius_m, "label": "diagnosis"}, replace=False)
    if c.kind == "wheel_impact":
        circ = 2 * np.pi * ctx.wheel_radius_m
        return sc.with_effect("wheel_impact", {"car": 1, "wheelset": 1, "force_N": values["force_N"],
                                               "duration_s": IMPACT_DURATION_S, "phase_m": values["phase_m"] % circ,
                                               "wheel_radius_m": ctx.wheel_radius_m, "label": "diagnosis"}, replace=False)
    if c.kind == "vehicle_bridge_interaction":
        if ctx.vbi_disabled:
            return sc.without_effect("vehicle_bridge_interaction")
        if ctx.switchable_presets and not ctx.dynamic_cars:
            d = sc.data
            for car in d["train"]["cars"]:
                if car["model"] == "moving_force" and car["preset"]:
                    car["model"] = "planar_car"
            return Scenario(d, sc.source, sc.base_dir)
        return sc.with_effect("vehicle_bridge_interaction", {"enabled": False, "label": "diagnosis"})
    if c.kind == "speed":
        return sc.with_value("train.speed_m_per_s", values["speed_m_per_s"])
    if c.kind in ("sensor_gain", "sensor_offset"):
        return sc  # applied to the signal, not the model run
    raise KeyError(c.kind)


def location_m(c: Candidate, values: dict):
    """Where on the bridge the effect sits [m], or None."""
    if c.kind == "stiffness_loss":
        return float(values["centre_m"])
    return None
