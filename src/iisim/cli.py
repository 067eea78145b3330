"""The ``iisim`` command line: a thin layer over the library (see README, "CLI tour")."""

from __future__ import annotations

import argparse
import sys

from iisim import __version__
from iisim.errors import IisimError


def _progress(msg: str) -> None:
    print(f"iisim: {msg}", file=sys.stderr, flush=True)


def _scenario(args):
    from iisim.scenario.load import load_scenario

    overrides = list(args.set or [])
    if getattr(args, "seed", None) is not None:
        overrides.append(f"simulation.seed={args.seed}")
    return load_scenario(args.scenario, overrides)


def cmd_presets(args) -> int:
    from iisim.scenario.load import list_presets

    presets = list_presets()
    width = max(map(len, presets))
    for name, text in presets.items():
        print(f"{name:<{width}}  {text}")
    return 0


def cmd_show(args) -> int:
    import tomli_w

    print(tomli_w.dumps(_scenario(args).to_dict()), end="")
    return 0


def cmd_simulate(args) -> int:
    from iisim.pipeline import simulate_to_dir

    scenario = _scenario(args)
    out = simulate_to_dir(scenario, args.out, force=args.force, figures=not args.no_figures,
                          progress=_progress)
    _print_simulation(out)
    return 0


def _print_simulation(out) -> None:
    import json
    from pathlib import Path

    run = json.loads((Path(out) / "run.json").read_text())
    sig = ", ".join(f"{k} {v:.4g}" for k, v in run["sigma_per_baseline"].items())
    print(f"wrote {out}: {run['n_points']} points on {run['n_baselines']} baselines "
          f"({run['dropped_points']} dropped below the minimum altitude)")
    print(f"photon flux {run['photon_flux_in_band']:.4g} ph m^-2 s^-1 in the band; "
          f"sigma per point: {sig}")
    print(f"total SNR {run['snr_total']:.1f}")


def _add_scenario_args(p, seed=True) -> None:
    p.add_argument("scenario", help="preset name (see 'iisim presets') or scenario TOML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a scenario value, e.g. --set campaign.nights=5 (repeatable)")
    if seed:
        p.add_argument("--seed", type=int, help="random seed (overrides simulation.seed)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="iisim", description="Simulate and analyse stellar intensity interferometry.")
    parser.add_argument("--version", action="version", version=f"iisim {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("presets", help="list the built-in scenarios")
    p.set_defaults(func=cmd_presets)

    p = sub.add_parser("show", help="print the resolved scenario as TOML")
    _add_scenario_args(p)
    p.set_defaults(func=cmd_show)

    p = sub.add_parser("simulate", help="simulate observations into a run directory")
    _add_scenario_args(p)
    p.add_argument("--out", required=True, help="output directory (must be empty or new)")
    p.add_argument("--force", action="store_true", help="replace a non-empty --out")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_simulate)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except IisimError as exc:
        print(f"iisim: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("iisim: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
