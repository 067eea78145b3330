"""Build a validated :class:`~iisim.scenario.model.Scenario` from a TOML file, a preset
name or a dictionary, with optional ``key=value`` overrides."""

from __future__ import annotations

import math
import re
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np
import tomli_w

from iisim.errors import ConfigError
from iisim.scenario.fields import Section
from iisim.scenario.model import (
    BASELINE_FRAMES, LIKELIHOODS, METHODS, PRIOR_KINDS, VISIBILITY_FORMS, ApertureSet,
    Campaign, Detector, InferenceOptions, Panel, Prior, Scenario, SimulationOptions, Site,
    Star, Telescope,
)

_PARAMETER = re.compile(r"^(R\d*|P|t0|u_ld|norm)$")
DYNESTY_BOUNDS = ("none", "single", "multi", "balls", "cubes")
DYNESTY_SAMPLES = ("auto", "unif", "rwalk", "slice", "rslice")


# ----------------------------------------------------------------------------- presets

def list_presets() -> dict[str, str]:
    """Preset name -> one-line description."""
    out = {}
    for item in sorted(resources.files("iisim.scenario.presets").iterdir(), key=lambda p: p.name):
        if item.name.endswith(".toml"):
            raw = tomllib.loads(item.read_text())
            out[item.name[:-5]] = raw.get("description", "")
    return out


def read_source(source) -> dict:
    """Raw dictionary of a preset name, a TOML path or a dictionary."""
    if isinstance(source, dict):
        return source
    text_source = str(source)
    presets = resources.files("iisim.scenario.presets")
    candidate = presets / f"{text_source}.toml"
    if not text_source.endswith(".toml") and candidate.is_file():
        text, where = candidate.read_text(), f"preset {text_source}"
    else:
        path = Path(text_source)
        if not path.is_file():
            raise ConfigError("scenario", text_source,
                              "not a preset name or an existing TOML file; presets: "
                              + ", ".join(list_presets()))
        text, where = path.read_text(), str(path)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("scenario", where, f"is not valid TOML ({exc})") from None


def load_scenario(source, overrides=()) -> Scenario:
    """Load and validate a scenario.

    Parameters
    ----------
    source : str, Path or dict
        A preset name (see :func:`list_presets`), a path to a TOML file, or the parsed dict.
    overrides : iterable of str
        ``"section.key=value"`` strings; the value is read as TOML (``5``, ``1.5``,
        ``"text"``, ``[1, 2]``), or as plain text when it is not valid TOML.
    """
    raw = read_source(source)
    raw = apply_overrides(raw, overrides)
    return scenario_from_dict(raw)


def apply_overrides(raw: dict, overrides) -> dict:
    import copy

    raw = copy.deepcopy(raw)
    for item in overrides or ():
        if "=" not in item:
            raise ConfigError("--set", item, "must look like section.key=value")
        key, text = item.split("=", 1)
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        node = raw
        parts = key.strip().split(".")
        for part in parts[:-1]:
            match = re.fullmatch(r"(\w+)\[(\d+)\]", part)
            if match:
                seq = node.get(match[1])
                if not isinstance(seq, list) or int(match[2]) >= len(seq):
                    raise ConfigError("--set", item, f"{match[1]} has no element {match[2]}")
                node = seq[int(match[2])]
            else:
                node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError("--set", item, f"{part} is not a section")
        node[parts[-1]] = value
    return raw


def write_scenario(scenario: Scenario, path) -> None:
    Path(path).write_text(tomli_w.dumps(scenario.to_dict()))


# ----------------------------------------------------------------------------- sections

def scenario_from_dict(raw: dict) -> Scenario:
    """Validate a parsed scenario; raises ConfigError naming the first bad field."""
    top = Section(raw, "")
    name = top.string("name", "scenario")
    description = top.string("description", "")
    campaign = _campaign(top.table("campaign"))
    star = _star(top.table("star"), campaign)
    site = _site(top.table("site"))
    apertures = _apertures(top.table("apertures"))
    detector = _detector(top.table("detector"))
    simulation = _simulation(top.table("simulation", None))
    inference = _inference(top.table("inference", None))
    top.finish()
    if apertures.kind == "telescopes" and simulation.baseline_frame != "aperture-plane" \
            and "baseline_frame" in raw.get("simulation", {}):
        raise ConfigError("simulation.baseline_frame", simulation.baseline_frame,
                          "applies to dish panels only; separate telescopes always use "
                          "ground baselines (leave it unset)")
    _check_rises(star, site, campaign)
    return Scenario(name=name, description=description, star=star, site=site,
                    apertures=apertures, detector=detector, campaign=campaign,
                    simulation=simulation, inference=inference)


def _angle(sec: Section, key: str, unit: str, lo: float, hi: float) -> float:
    """An angle given as ``key_deg`` (number) or ``key`` (sexagesimal text)."""
    if sec.has(key):
        from astropy.coordinates import Angle

        text = sec.string(key)
        try:
            value = Angle(text, unit=unit).deg
        except Exception:
            raise ConfigError(sec.field(key), text,
                              "must be an angle such as '02h31m49.09s' or '+89d15m50.8s'") from None
        if not lo <= value <= hi:
            raise ConfigError(sec.field(key), text, f"must lie in [{lo:g}, {hi:g}] deg")
        return float(value)
    return sec.number(f"{key}_deg", ge=lo, le=hi, unit="deg")


def _star(sec: Section, campaign: Campaign) -> Star:
    ra = _angle(sec, "ra", "hourangle", 0.0, 360.0)
    dec = _angle(sec, "dec", "deg", -90.0, 90.0)
    sin_amps = sec.numbers("sin_amplitudes_ls", (), unit="light-seconds")
    cos_amps = sec.numbers("cos_amplitudes_ls", (), unit="light-seconds")
    if len(sin_amps) != len(cos_amps):
        raise ConfigError(sec.field("cos_amplitudes_ls"), list(cos_amps),
                          f"must have as many entries as sin_amplitudes_ls ({len(sin_amps)}); "
                          "use 0 for a missing term")
    radius = sec.number("radius_ls", gt=0, unit="light-seconds")
    if sum(abs(a) for a in sin_amps + cos_amps) >= radius:
        raise ConfigError(sec.field("sin_amplitudes_ls"), list(sin_amps),
                          "the pulsation amplitudes must sum to less than radius_ls, "
                          "so that the radius stays positive")
    t0 = sec.number("t0_mjd", None, unit="MJD")
    star = Star(
        name=sec.string("name", "star"),
        ra_deg=ra, dec_deg=dec,
        temperature_k=sec.number("temperature_k", gt=0, unit="K"),
        distance_ls=sec.number("distance_ls", gt=0, unit="light-seconds"),
        radius_ls=radius,
        period_d=sec.number("period_d", gt=0, unit="days"),
        t0_mjd=campaign.windows_mjd[0][0] if t0 is None else t0,
        sin_amplitudes_ls=sin_amps, cos_amplitudes_ls=cos_amps,
        limb_darkening=sec.number("limb_darkening", 0.0, ge=0, le=1),
    )
    if star.radius_ls >= star.distance_ls:
        raise ConfigError(sec.field("radius_ls"), radius, "must be smaller than distance_ls")
    sec.finish()
    return star


def _site(sec: Section) -> Site:
    site = Site(name=sec.string("name", "site"),
                latitude_deg=sec.number("latitude_deg", ge=-90, le=90, unit="deg"),
                longitude_deg=sec.number("longitude_deg", ge=-180, le=360, unit="deg, east"),
                height_m=sec.number("height_m", 0.0, ge=-500, le=9000, unit="m"))
    sec.finish()
    return site


def _apertures(sec: Section) -> ApertureSet:
    kind = sec.string("kind", choices=("telescopes", "dish"))
    if kind == "dish":
        diameter = sec.number("dish_diameter_m", gt=0, unit="m")
        items = []
        for s in sec.tables("panel"):
            items.append(Panel(name=s.string("name", f"P{len(items) + 1}"),
                               x_m=s.number("x_m", unit="m"), y_m=s.number("y_m", unit="m"),
                               side_m=s.number("side_m", gt=0, unit="m"),
                               area_m2=s.number("area_m2", gt=0, unit="m^2")))
            s.finish()
        _check_panels(sec, items, diameter)
    else:
        diameter = None
        items = []
        for s in sec.tables("telescope"):
            items.append(Telescope(name=s.string("name", f"T{len(items) + 1}"),
                                   east_m=s.number("east_m", unit="m"),
                                   north_m=s.number("north_m", unit="m"),
                                   up_m=s.number("up_m", 0.0, unit="m"),
                                   area_m2=s.number("area_m2", gt=0, unit="m^2"),
                                   diameter_m=s.number("diameter_m", 0.0, ge=0, unit="m")))
            s.finish()
        _check_telescopes(sec, items)
    names = [a.name for a in items]
    if len(set(names)) != len(names):
        raise ConfigError(sec.field("name"), names, "aperture names must be unique")
    sec.finish()
    return ApertureSet(kind=kind, apertures=tuple(items), dish_diameter_m=diameter)


def _check_panels(sec: Section, panels: list[Panel], diameter: float) -> None:
    if len(panels) < 2:
        raise ConfigError(sec.field("panel"), len(panels), "need at least 2 panels")
    for i, p in enumerate(panels):
        corner = math.hypot(abs(p.x_m) + p.side_m / 2, abs(p.y_m) + p.side_m / 2)
        if corner > diameter / 2 + 1e-9:
            raise ConfigError(f"{sec.field('panel')}[{i}]", f"x_m={p.x_m}, y_m={p.y_m}",
                              f"panel {p.name} reaches {corner:.3f} m from the centre, "
                              f"outside the dish (radius {diameter / 2:g} m)")
        for j, q in enumerate(panels[:i]):
            reach = (p.side_m + q.side_m) / 2
            if abs(p.x_m - q.x_m) < reach - 1e-9 and abs(p.y_m - q.y_m) < reach - 1e-9:
                raise ConfigError(f"{sec.field('panel')}[{i}]", f"x_m={p.x_m}, y_m={p.y_m}",
                                  f"panel {p.name} overlaps panel {q.name}")


def _check_telescopes(sec: Section, scopes: list[Telescope]) -> None:
    if len(scopes) < 2:
        raise ConfigError(sec.field("telescope"), len(scopes), "need at least 2 telescopes")
    for i, a in enumerate(scopes):
        for b in scopes[:i]:
            dist = math.dist((a.east_m, a.north_m, a.up_m), (b.east_m, b.north_m, b.up_m))
            if dist <= max((a.diameter_m + b.diameter_m) / 2, 1e-6):
                raise ConfigError(f"{sec.field('telescope')}[{i}]",
                                  f"east_m={a.east_m}, north_m={a.north_m}",
                                  f"telescope {a.name} is {dist:.3f} m from {b.name}: they "
                                  "overlap (closer than their mean diameter)")


def _detector(sec: Section) -> Detector:
    det = Detector(
        wavelength_nm=sec.number("wavelength_nm", gt=0, unit="nm"),
        bandwidth_nm=sec.number("bandwidth_nm", gt=0, unit="nm"),
        time_resolution_ns=sec.number("time_resolution_ns", gt=0, unit="ns"),
        channels=sec.integer("channels", 1, ge=1),
        quantum_efficiency=sec.number("quantum_efficiency", 1.0, gt=0, le=1),
        loss_factor=sec.number("loss_factor", 1.0, gt=0, le=1),
        polarisations=sec.integer("polarisations", 1, ge=1, le=2),
    )
    if det.bandwidth_nm >= det.wavelength_nm:
        raise ConfigError(sec.field("bandwidth_nm"), det.bandwidth_nm,
                          "must be smaller than wavelength_nm")
    sec.finish()
    return det


def _utc_mjd(field: str, text) -> float:
    from astropy.time import Time

    if not isinstance(text, str):
        raise ConfigError(field, text, "must be a UTC date-time text such as '2025-11-01T14:00:00'")
    try:
        return float(Time(text, scale="utc").mjd)
    except Exception:
        raise ConfigError(field, text,
                          "must be a UTC date-time such as '2025-11-01T14:00:00'") from None


def _campaign(sec: Section) -> Campaign:
    averaging = sec.number("averaging_min", gt=0, unit="minutes")
    min_alt = sec.number("min_altitude_deg", 0.0, ge=-90, lt=90, unit="deg")
    if sec.has("nights_utc"):
        windows_raw = sec._get("nights_utc", None)
        if not isinstance(windows_raw, list) or not windows_raw:
            raise ConfigError(sec.field("nights_utc"), windows_raw,
                              "must be a non-empty list of [start_utc, end_utc] pairs")
        windows, texts = [], []
        for i, pair in enumerate(windows_raw):
            f = f"{sec.field('nights_utc')}[{i}]"
            if not isinstance(pair, list) or len(pair) != 2:
                raise ConfigError(f, pair, "must be a pair [start_utc, end_utc]")
            start, end = _utc_mjd(f, pair[0]), _utc_mjd(f, pair[1])
            if end <= start:
                raise ConfigError(f, pair, "the end must come after the start")
            windows.append((start, end))
            texts.append((pair[0], pair[1]))
        for key in ("start_utc", "nights", "hours_per_night"):
            if sec.has(key):
                raise ConfigError(sec.field(key), sec.raw[key],
                                  "give either nights_utc or start_utc/nights/hours_per_night")
        campaign = Campaign(averaging_min=averaging, min_altitude_deg=min_alt,
                            windows_mjd=tuple(windows), nights_utc=tuple(texts))
    else:
        start_text = sec.string("start_utc")
        start = _utc_mjd(sec.field("start_utc"), start_text)
        nights = sec.integer("nights", ge=1)
        hours = sec.number("hours_per_night", gt=0, le=24, unit="hours")
        windows = tuple((start + k, start + k + hours / 24.0) for k in range(nights))
        campaign = Campaign(averaging_min=averaging, min_altitude_deg=min_alt,
                            windows_mjd=windows, start_utc=start_text, nights=nights,
                            hours_per_night=hours)
    shortest_h = min(e - s for s, e in campaign.windows_mjd) * 24
    if averaging / 60 > shortest_h + 1e-9:
        raise ConfigError(sec.field("averaging_min"), averaging,
                          f"must not exceed the shortest night ({shortest_h * 60:g} minutes)")
    sec.finish()
    return campaign


def _simulation(sec: Section) -> SimulationOptions:
    sim = SimulationOptions(
        seed=sec.integer("seed", 0, ge=0),
        baseline_frame=sec.string("baseline_frame", "aperture-plane", choices=BASELINE_FRAMES),
        visibility=sec.string("visibility", "normalised", choices=VISIBILITY_FORMS),
        noise_scale=sec.number("noise_scale", 1.0, gt=0),
    )
    sec.finish()
    return sim


def _inference(sec: Section) -> InferenceOptions:
    free = sec.strings("free", ("R", "R1", "R2"))
    if not free:
        raise ConfigError(sec.field("free"), [], "must name at least one parameter")
    for name in free:
        _check_parameter_name(sec.field("free"), name)
    if len(set(free)) != len(free):
        raise ConfigError(sec.field("free"), list(free), "parameter names must not repeat")
    priors = {}
    psec = sec.table("priors", None)
    for name in list(psec.raw):
        _check_parameter_name(psec.field(name), name)
        priors[name] = _prior(psec.table(name))
    psec.finish()
    opts = InferenceOptions(
        free=free,
        likelihood=sec.string("likelihood", "gaussian", choices=LIKELIHOODS),
        method=sec.string("method", "auto", choices=METHODS),
        nlive=sec.integer("nlive", 250, ge=10),
        bound=sec.string("bound", "single", choices=DYNESTY_BOUNDS),
        sample=sec.string("sample", "auto", choices=DYNESTY_SAMPLES),
        dlogz=sec.number("dlogz", 0.1, gt=0),
        compare_static=sec.boolean("compare_static", True),
        priors=priors,
    )
    if opts.likelihood == "marginalised-normalisation" and "norm" in free:
        raise ConfigError(sec.field("free"), list(free),
                          "'norm' cannot be free when the likelihood marginalises it")
    sec.finish()
    return opts


def _check_parameter_name(field: str, name: str) -> None:
    if not isinstance(name, str) or not _PARAMETER.match(name) or name == "R0":
        raise ConfigError(field, name,
                          "unknown parameter; allowed: R (mean radius), R1, R2, R3, ... "
                          "(sine and cosine amplitude of harmonic 1, 2, ...), P (period), "
                          "t0, u_ld (limb darkening), norm (|V|^2 normalisation)")


def _prior(sec: Section) -> Prior:
    kind = sec.string("kind", choices=PRIOR_KINDS)
    if kind == "normal":
        prior = Prior(kind, lower=sec.number("lower", None), upper=sec.number("upper", None),
                      mean=sec.number("mean"), std=sec.number("std", gt=0))
    else:
        prior = Prior(kind, lower=sec.number("lower", gt=0 if kind == "log-uniform" else None),
                      upper=sec.number("upper"))
    if prior.lower is not None and prior.upper is not None and prior.lower >= prior.upper:
        raise ConfigError(sec.field("lower"), prior.lower,
                          f"must be smaller than upper ({prior.upper:g})")
    if (prior.lower is None) != (prior.upper is None):
        raise ConfigError(sec.field("lower" if prior.lower is None else "upper"), None,
                          "give both lower and upper, or neither")
    sec.finish()
    return prior


def _check_rises(star: Star, site: Site, campaign: Campaign) -> None:
    """The highest altitude a star reaches is 90 - |latitude - declination| (deg)."""
    highest = 90.0 - abs(site.latitude_deg - star.dec_deg)
    if highest < campaign.min_altitude_deg:
        raise ConfigError("campaign.min_altitude_deg", campaign.min_altitude_deg,
                          f"{star.name} (dec {star.dec_deg:.2f} deg) never rises above "
                          f"{highest:.2f} deg at {site.name} (latitude {site.latitude_deg:.2f} "
                          "deg); lower min_altitude_deg or choose another site or target")


