"""Outputs of a diagnosis: diagnosis.json, calibrated.toml and report.html (plots inline)."""
from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np

from ..io import atomic_write_json, atomic_write_text


def write_outputs(result: dict, out_dir, plots: bool = True) -> Path:
    """Write the three files into ``out_dir`` (atomically); returns the folder."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cal = out / "calibrated.toml"
    result["_calibrated_scenario"].write(cal)
    result["calibrated_scenario"] = str(cal.resolve())
    public = {k: v for k, v in result.items() if not k.startswith("_")}
    atomic_write_json(out / "diagnosis.json", public)
    atomic_write_text(out / "report.html", _html(result, plots))
    return out


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    import matplotlib.pyplot as plt

    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _plot_signals(a) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(a["names"])
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.9 * n), sharex=True, squeeze=False)
    for k, ax in enumerate(axes[:, 0]):
        ax.plot(a["t"], a["y"][k], color="0.55", lw=0.8, label="recording (offset removed)")
        ax.plot(a["t"], a["nominal"][k], color="tab:red", lw=1.0, label="nominal (aligned)")
        ax.plot(a["t"], a["calibrated"][k], color="tab:blue", lw=1.0, ls="--", label="calibrated")
        for tt in (a["t_on"], a["t_off"]):
            ax.axvline(tt, color="k", lw=0.5, ls=":")
        ax.set_ylabel(a["names"][k], fontsize=8)
    axes[0, 0].legend(loc="upper right", fontsize=7, ncol=3)
    axes[-1, 0].set_xlabel("time on the recording clock [s]")
    return _png(fig)


def _plot_atlas(a) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cells = a["cells"]
    wins = ["approach", "on_span", "free_vibration"]
    cols = [(w, b) for w in wins for b in a["bands"]]
    names = a["names"]
    M = np.full((len(names), len(cols)), np.nan)
    S = np.zeros_like(M, bool)
    for c in cells:
        if (c["window"], c["band"]) in cols:
            i, j = names.index(c["sensor"]), cols.index((c["window"], c["band"]))
            M[i, j] = c["significance"]
            S[i, j] = c["significant"]
    fig, ax = plt.subplots(figsize=(min(1.0 + 0.55 * len(cols), 16), 0.45 * len(names) + 2.2))
    im = ax.imshow(np.log10(np.clip(M, 0.1, 1e3)), aspect="auto", cmap="magma_r", vmin=-0.3, vmax=2.0)
    for i in range(len(names)):
        for j in range(len(cols)):
            if np.isfinite(M[i, j]):
                ax.text(j, i, f"{M[i, j]:.1f}" + ("*" if S[i, j] else ""), ha="center", va="center", fontsize=6,
                        color="white" if M[i, j] > 10 else "black")
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_xticks(range(len(cols)), [f"{w}\n{b}" for w, b in cols], rotation=90, fontsize=6)
    fig.colorbar(im, ax=ax, label="log10(residual rms / noise rms)")
    ax.set_title("Residual atlas (* = significant)")
    return _png(fig)


def _html(result: dict, plots: bool) -> str:
    a = result["_arrays"]
    e = html.escape
    parts = ["<!doctype html><html><head><meta charset='utf-8'><title>trainbridge diagnosis</title>",
             "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse;font-size:12px}"
             "td,th{border:1px solid #ccc;padding:3px 6px}</style></head><body>",
             f"<h1>Diagnosis of {e(str(result['recording']))}</h1>",
             f"<p>Nominal scenario: {e(str(result['scenario']))}. Calibrated scenario: {e(str(result.get('calibrated_scenario', '')))}.</p>",
             "<h2>What we found</h2><ul>" + "".join(f"<li>{e(s)}</li>" for s in result["sentences"]) + "</ul>",
             f"<p><b>Chosen:</b> {e(', '.join(result['chosen']))}. Wall time {result['wall_time_s']:.1f} s, "
             f"{result['simulations']} simulations.</p>"]
    al = result["alignment"]
    parts.append("<h2>Alignment (checked before any physics is blamed)</h2><table><tr><th>quantity</th><th>value</th></tr>")
    for k in ("time_offset_s", "speed_nominal_m_per_s", "speed_m_per_s", "speed_error_percent", "load_factor", "nrmse_nominal_unaligned", "nrmse_aligned", "nrmse_noise_floor"):
        parts.append(f"<tr><td>{k}</td><td>{al[k]:.5g}</td></tr>")
    parts.append("</table><table><tr><th>sensor</th><th>offset</th><th>significant</th><th>free gain</th><th>gain outlier</th><th>noise std</th></tr>")
    for n, c in al["channels"].items():
        parts.append(f"<tr><td>{e(n)}</td><td>{c['offset']:.4g}</td><td>{c['offset_significant']}</td><td>{c['gain_free_fit']:.4f}</td>"
                     f"<td>{c['gain_outlier']}</td><td>{c['noise_std']:.3g}</td></tr>")
    parts.append("</table>")
    if plots:
        parts.append(f"<h2>Recording, nominal and calibrated model</h2><img src='data:image/png;base64,{_plot_signals(a)}'>")
        parts.append(f"<h2>Residual atlas</h2><p>Each cell: rms of the residual in a time window and frequency band divided by the noise rms of the "
                     f"same band in the quiet part of the recording.</p><img src='data:image/png;base64,{_plot_atlas(a)}'>")
    parts.append("<h2>Hypotheses (ranked by score = ΔBIC against the baseline)</h2><table><tr><th>effect</th><th>parameters</th>"
                 "<th>location m</th><th>NRMSE before</th><th>NRMSE after</th><th>score</th><th>excess removed</th><th>accepted</th><th>why shortlisted</th></tr>")
    for h in result["hypotheses"] + result["second_step"]:
        pr = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in h["parameters"].items())
        loc = "" if h.get("location_m") is None else f"{h['location_m']:.2f}"
        parts.append(f"<tr><td>{e(h['key'])}</td><td>{e(pr)}</td><td>{loc}</td><td>{h['nrmse_before']:.4f}</td><td>{h['nrmse_after']:.4f}</td>"
                     f"<td>{h['score']:.1f}</td><td>{h.get('excess_misfit_removed', float('nan')):.2f}</td><td>{h.get('accepted', '')}</td><td>{e(h.get('reason', ''))}</td></tr>")
    parts.append("</table><h2>Where the mismatch is significant</h2><table><tr><th>sensor</th><th>window</th><th>band</th><th>Hz</th><th>rms/noise</th><th>z</th></tr>")
    for c in result["mismatch"]:
        if c["significant"]:
            parts.append(f"<tr><td>{e(c['sensor'])}</td><td>{c['window']}</td><td>{c['band']}</td><td>{c['band_hz'][0]:.2f}-{c['band_hz'][1]:.2f}</td>"
                         f"<td>{c['significance']:.2f}</td><td>{c['z']:.1f}</td></tr>")
    parts.append("</table></body></html>")
    return "\n".join(parts)
