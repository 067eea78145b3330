"""The scenario: small frozen value objects for one simulated observing campaign.

A :class:`Scenario` holds a :class:`Star`, a :class:`Site`, an :class:`ApertureSet`
(separate telescopes on the ground, or panels on one dish), a :class:`Detector`, a
:class:`Campaign`, :class:`SimulationOptions` and :class:`InferenceOptions`. The objects are
built and validated by :func:`iisim.scenario.load.scenario_from_dict`; their field names are
the keys of the scenario TOML file, so ``Scenario.to_dict()`` writes a file that loads back
to the same scenario. Units are in the names (``radius_ls`` light-seconds, ``_nm``, ``_m``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from iisim.physics.visibility import VISIBILITY_FORMS  # noqa: F401  (re-exported)

LIGHT_SECOND_M = 299_792_458.0
SECONDS_PER_DAY = 86_400.0

BASELINE_FRAMES = ("aperture-plane", "ground")
LIKELIHOODS = ("gaussian", "marginalised-normalisation")
METHODS = ("auto", "dynesty", "importance")
PRIOR_KINDS = ("uniform", "log-uniform", "normal")


@dataclass(frozen=True)
class Star:
    """A radially pulsating uniform or limb-darkened disk.

    R(t) = radius_ls + sum_k [S_k sin(2 pi k (t - t0)/P) + C_k cos(2 pi k (t - t0)/P)]
    (paper eq. 1 for k = 1 with R1 = S_1, R2 = C_1). Only R/D enters the visibility.
    """

    name: str
    ra_deg: float
    dec_deg: float
    temperature_k: float
    distance_ls: float
    radius_ls: float
    period_d: float
    t0_mjd: float
    sin_amplitudes_ls: tuple[float, ...] = ()
    cos_amplitudes_ls: tuple[float, ...] = ()
    limb_darkening: float = 0.0

    @property
    def harmonics(self) -> int:
        return len(self.sin_amplitudes_ls)

    @property
    def is_static(self) -> bool:
        return not any(self.sin_amplitudes_ls) and not any(self.cos_amplitudes_ls)

    @property
    def theta_radius_rad(self) -> float:
        """Mean angular radius R/D (rad)."""
        return self.radius_ls / self.distance_ls

    def static(self) -> "Star":
        """The same star with all pulsation amplitudes set to zero."""
        return dataclasses.replace(self, sin_amplitudes_ls=(0.0,) * self.harmonics,
                                   cos_amplitudes_ls=(0.0,) * self.harmonics)


@dataclass(frozen=True)
class Site:
    name: str
    latitude_deg: float
    longitude_deg: float
    height_m: float = 0.0


@dataclass(frozen=True)
class Telescope:
    """A separate telescope; position East, North, Up (m) from the array reference."""

    name: str
    east_m: float
    north_m: float
    up_m: float
    area_m2: float
    diameter_m: float


@dataclass(frozen=True)
class Panel:
    """A square sub-aperture on one steerable dish; offset (x, y) in the aperture plane.

    x is horizontal (to the right seen from behind the dish), y along elevation (up).
    """

    name: str
    x_m: float
    y_m: float
    side_m: float
    area_m2: float


@dataclass(frozen=True)
class ApertureSet:
    """The light collectors: ``kind`` is "telescopes" or "dish" (panels on one dish)."""

    kind: str
    apertures: tuple
    dish_diameter_m: float | None = None

    @property
    def names(self) -> list[str]:
        return [a.name for a in self.apertures]

    @property
    def areas_m2(self) -> np.ndarray:
        return np.array([a.area_m2 for a in self.apertures])

    def positions_m(self) -> np.ndarray:
        """(n, 3) ENU positions of telescopes, or (n, 2) aperture-plane panel offsets."""
        if self.kind == "dish":
            return np.array([[a.x_m, a.y_m] for a in self.apertures])
        return np.array([[a.east_m, a.north_m, a.up_m] for a in self.apertures])

    def to_dict(self) -> dict:
        out = {"kind": self.kind}
        if self.kind == "dish":
            out["dish_diameter_m"] = self.dish_diameter_m
            out["panel"] = [dataclasses.asdict(a) for a in self.apertures]
        else:
            out["telescope"] = [dataclasses.asdict(a) for a in self.apertures]
        return out


@dataclass(frozen=True)
class Detector:
    wavelength_nm: float
    bandwidth_nm: float
    time_resolution_ns: float
    channels: int = 1
    quantum_efficiency: float = 1.0
    loss_factor: float = 1.0
    polarisations: int = 1

    @property
    def wavelength_m(self) -> float:
        return self.wavelength_nm * 1e-9

    @property
    def bandwidth_m(self) -> float:
        return self.bandwidth_nm * 1e-9

    @property
    def time_resolution_s(self) -> float:
        return self.time_resolution_ns * 1e-9


@dataclass(frozen=True)
class Campaign:
    """Observing nights: either ``nights`` nights of ``hours_per_night`` from ``start_utc``
    (one solar day apart), or explicit ``nights_utc`` windows [[start, end], ...]."""

    averaging_min: float
    min_altitude_deg: float
    windows_mjd: tuple[tuple[float, float], ...]
    start_utc: str | None = None
    nights: int | None = None
    hours_per_night: float | None = None
    nights_utc: tuple[tuple[str, str], ...] | None = None

    @property
    def n_nights(self) -> int:
        return len(self.windows_mjd)

    @property
    def averaging_s(self) -> float:
        return self.averaging_min * 60.0

    def point_times_mjd(self) -> tuple[np.ndarray, np.ndarray]:
        """Mid-times (MJD UTC) of every averaged point and the night index of each."""
        step = self.averaging_s / SECONDS_PER_DAY
        times, night = [], []
        for k, (start, end) in enumerate(self.windows_mjd):
            n = int(np.floor((end - start) / step + 1e-9))
            times.append(start + (np.arange(n) + 0.5) * step)
            night.append(np.full(n, k))
        return np.concatenate(times), np.concatenate(night)

    def to_dict(self) -> dict:
        out = {"averaging_min": self.averaging_min, "min_altitude_deg": self.min_altitude_deg}
        if self.nights_utc is not None:
            out["nights_utc"] = [list(w) for w in self.nights_utc]
        else:
            out.update(start_utc=self.start_utc, nights=self.nights,
                       hours_per_night=self.hours_per_night)
        return out


@dataclass(frozen=True)
class SimulationOptions:
    """seed: every random draw; baseline_frame: how dish panels map to baselines
    ("aperture-plane", correct; "ground", the paper's treatment); visibility: "normalised"
    2 J1(x)/x, or the paper's literal J1(rho theta)/(rho theta); noise_scale multiplies sigma."""

    seed: int = 0
    baseline_frame: str = "aperture-plane"
    visibility: str = "normalised"
    noise_scale: float = 1.0


@dataclass(frozen=True)
class Prior:
    """Prior of one parameter: uniform or log-uniform on [lower, upper], or normal(mean, std)
    optionally truncated to [lower, upper]."""

    kind: str
    lower: float | None = None
    upper: float | None = None
    mean: float | None = None
    std: float | None = None


@dataclass(frozen=True)
class InferenceOptions:
    free: tuple[str, ...] = ("R", "R1", "R2")
    likelihood: str = "gaussian"
    method: str = "auto"
    nlive: int = 250
    bound: str = "single"
    sample: str = "auto"
    dlogz: float = 0.1
    compare_static: bool = True
    priors: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        out["priors"] = {k: {kk: vv for kk, vv in dataclasses.asdict(p).items() if vv is not None}
                         for k, p in self.priors.items()}
        return out


@dataclass(frozen=True)
class Scenario:
    name: str
    star: Star
    site: Site
    apertures: ApertureSet
    detector: Detector
    campaign: Campaign
    simulation: SimulationOptions
    inference: InferenceOptions
    description: str = ""

    def to_dict(self) -> dict:
        """The resolved scenario as TOML-ready nested dictionaries."""
        star = dataclasses.asdict(self.star)
        return _drop_none({
            "name": self.name,
            "description": self.description,
            "star": star,
            "site": dataclasses.asdict(self.site),
            "apertures": self.apertures.to_dict(),
            "detector": dataclasses.asdict(self.detector),
            "campaign": self.campaign.to_dict(),
            "simulation": dataclasses.asdict(self.simulation),
            "inference": self.inference.to_dict(),
        })

    def replace(self, **sections) -> "Scenario":
        return dataclasses.replace(self, **sections)


def _drop_none(value):
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    if isinstance(value, (list, tuple)):
        return [_drop_none(v) for v in value]
    return value
