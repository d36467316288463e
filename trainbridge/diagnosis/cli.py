"""``trainbridge diagnose SCENARIO.toml RECORDING.csv --out DIR``."""
from __future__ import annotations

import argparse

from ..cli_args import integer, number


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", help="nominal scenario TOML (its [[sensors]] name the recording's columns)")
    p.add_argument("recording", help="CSV with time_s and one column per sensor, SI units")
    p.add_argument("--out", required=True, help="output folder: diagnosis.json, calibrated.toml, report.html")
    p.add_argument("--workers", type=integer(1, 256), default=2, help="processes calibrating candidates in parallel (default 2)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address, e.g. tcp://host:8786: calibrate the candidates on that cluster "
                        "(instead of --workers local processes; pip install 'trainbridge[cluster]')")
    p.add_argument("--max-sims", type=integer(1), default=40, help="simulation budget per candidate calibration (default 40)")
    p.add_argument("--band-hz", type=number(0.0, lo_open=True), default=None, help="upper edge of the compared band [Hz] (default min(0.35 fs, 30))")
    p.add_argument("--no-second", action="store_true", help="do not look for a second effect")
    p.add_argument("--load-tolerance", type=number(0.0, 0.5, hi_open=True), default=0.10,
                   help="fit the train load factor within 1 ± this [-] (default 0.10; 0 = the scenario's loads are known)")
    p.add_argument("--no-plots", action="store_true", help="report.html without plots")
    p.add_argument("--progress", choices=("auto", "on", "off"), default="auto",
                   help="stages, candidates, simulations out of the budget and time left on stderr "
                        "(auto = on; one line on a terminal, a log line every 10 s otherwise; --quiet: off)")


def main(args) -> int:
    from .diagnose import diagnose

    res = diagnose(args.scenario, args.recording, args.out, workers=args.workers, max_sims=args.max_sims,
                   f_cut_hz=args.band_hz, second_effect=not args.no_second, plots=not args.no_plots,
                   load_tolerance=args.load_tolerance, progress=args.progress,
                   scheduler=args.scheduler)
    for s in res["sentences"]:
        print(s)
    print(f"chosen: {', '.join(res['chosen'])}  ({res['wall_time_s']:.1f} s) -> {args.out}")
    return 0
