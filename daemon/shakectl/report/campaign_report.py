"""Plots of a campaign report and its one HTML page, from the data `shakectl report` computed.

Usage: python3 campaign_report.py DATA.json OUT_DIR
Writes OUT_DIR/*.png (fixed pixel sizes: FIGURES below) and OUT_DIR/index.html, which holds
every plot inline (base64), so that it opens anywhere, with no network. Prints one line per file.
The numbers come computed; this file only draws (matplotlib, Debian's python3-matplotlib).
"""
import base64
import html
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402

DPI = 100


def figure(width_px, height_px, rows=1, cols=1, **kw):
    fig, axes = plt.subplots(rows, cols, figsize=(width_px / DPI, height_px / DPI), dpi=DPI,
                             squeeze=False, **kw)
    return fig, axes


def save(fig, out_dir, name, written):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=DPI)  # never bbox_inches="tight": the pixel size is part of the contract
    plt.close(fig)
    written.append(name)
    print(path)


def quiet(channel):
    return channel["reference_rms_g"] <= 1e-9


def unit(ch):
    """The channel's unit: g, or rad/s^2 for a rotation (older reports: g)."""
    return ch.get("unit", "g")


def quantity(ch):
    return "angular acceleration" if unit(ch) != "g" else "acceleration"


def units_of(chans):
    """One unit for a plot of several channels, or what each is in."""
    seen = sorted({unit(ch) for ch in chans})
    return seen[0] if len(seen) == 1 else " or ".join(seen) + " (each channel's own)"


def psd_unit(chans):
    units = sorted({unit(ch) for ch in chans})
    squared = [u + "^2" if u == "g" else f"({u})^2" for u in units]
    return " or ".join(s + "/Hz" for s in squared)


def rmse_plots(d, out_dir, written):
    s = d["summary"]
    its = s["iterations"]
    ks = [e["k"] for e in its]
    runs = [e["table_runs"] for e in its]
    fig, ax = figure(1200, 450, 1, 2)
    for c, ch in enumerate(d["channels"]):
        ax[0][0].plot(ks, [e["rmse_abs_g"][c] for e in its], "o-", label=ch["name"])
        if not quiet(ch):
            ax[0][1].plot(ks, [100 * e["rmse_rel"][c] for e in its], "o-", label=ch["name"])
    ax[0][0].set(xlabel="iteration k", ylabel=f"RMSE, {units_of(d['channels'])}",
                 title="absolute RMSE (control band)")
    ax[0][1].set(xlabel="iteration k", ylabel="RMSE, % of the reference RMS",
                 title="relative RMSE (quiet channels: absolute only)")
    for a in ax[0]:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
        a.set_xticks(ks)
    fig.tight_layout()
    save(fig, out_dir, "rmse_iterations.png", written)

    fig, ax = figure(800, 450)
    for c, ch in enumerate(d["channels"]):
        if quiet(ch):
            continue
        ax[0][0].plot(runs, [100 * e["rmse_rel"][c] for e in its], "o-", label=ch["name"])
    ax[0][0].set(xlabel="table runs (cumulative, identification excluded)",
                 ylabel="relative RMSE, %", title="relative RMSE versus table runs")
    ax[0][0].grid(True, alpha=0.3)
    ax[0][0].legend(fontsize=8)
    fig.tight_layout()
    save(fig, out_dir, "rmse_table_runs.png", written)


def envelope_plot(ax, trace, color, label, width, zorder):
    """A min/max trace (its two bounds, filled between): the achieved broad beneath, the
    reference thin on top, so that both show where they agree and where they part."""
    t, lo, hi = trace["t_s"], trace["min"], trace["max"]
    ax.fill_between(t, lo, hi, color=color, alpha=0.5, lw=0, zorder=zorder)
    ax.plot(t, hi, lw=width, color=color, label=label, zorder=zorder)
    ax.plot(t, lo, lw=width, color=color, zorder=zorder)


def time_plots(d, out_dir, written):
    lo_hz, hi_hz = d["summary"].get("metrics_band_hz", [0.1, 20])
    for ch in d["channels"]:
        tr = ch["trace"]
        t0, t1 = tr["arias_5_95_s"]
        fig = plt.figure(figsize=(1200 / DPI, 600 / DPI), dpi=DPI)
        grid = fig.add_gridspec(2, 2, width_ratios=[3, 2])
        whole = fig.add_subplot(grid[0, 0])
        zoom = fig.add_subplot(grid[0, 1])
        err = fig.add_subplot(grid[1, :], sharex=whole)
        for ax, part in ((whole, tr["whole"]), (zoom, tr["strong"])):
            envelope_plot(ax, part["achieved"], "tab:orange", "achieved", 2.2, 2)
            envelope_plot(ax, part["reference"], "navy", "reference", 0.7, 3)
            ax.set(ylabel=f"{quantity(ch)}, {unit(ch)}")
            ax.grid(True, alpha=0.3)
        whole.axvspan(t0, t1, color="0.92", zorder=0)
        whole.set(title=f"{ch['name']}: reference and achieved, iteration {d['last_k']}")
        whole.legend(fontsize=8, loc="upper right")
        zoom.set(title=f"strong motion (Arias 5-95 %, {t0:.1f}-{t1:.1f} s)", xlabel="time, s")
        envelope_plot(err, tr["whole"]["error"], "tab:red", "error", 0.8, 2)
        err.set(xlabel="time, s", ylabel=f"error, {unit(ch)}",
                title=f"error in the control band {lo_hz:g}-{hi_hz:g} Hz (as the RMSE table)")
        err.grid(True, alpha=0.3)
        fig.tight_layout()
        save(fig, out_dir, f"time_{ch['name']}.png", written)


def error_spectra(d, out_dir, written):
    f = d["psd_f_hz"]
    fig, ax = figure(1000, 600)
    for ch in d["channels"]:
        line, = ax[0][0].semilogy(f[1:], ch["error_psd_g2_per_hz"][1:], lw=0.9,
                                  label=f"{ch['name']} error")
        ax[0][0].semilogy(f[1:], ch["reference_psd_g2_per_hz"][1:], lw=0.6, ls=":",
                          color=line.get_color())
    lo, hi = d["summary"].get("metrics_band_hz", [0.1, 20])
    ax[0][0].axvspan(lo, hi, color="0.9", zorder=0)
    ax[0][0].set(xlim=(0, min(d["fs_hz"] / 2, 2 * hi)), xlabel="frequency, Hz",
                 ylabel=f"PSD, {psd_unit(d['channels'])}",
                 title=f"error spectra, iteration {d['last_k']} (dotted: reference; "
                       f"grey: control band; Welch, {d['psd_segment']} samples)")
    ax[0][0].grid(True, which="both", alpha=0.3)
    ax[0][0].legend(fontsize=8, ncol=2)
    fig.tight_layout()
    save(fig, out_dir, "error_spectra.png", written)


def frf_plot(d, out_dir, written):
    import numpy as np  # with matplotlib

    frf = d["frf"]
    f = frf["f_hz"]
    band = frf.get("band_hz") or d["summary"].get("metrics_band_hz", [0.1, 20])
    source = d["summary"]["frf"].get("source", "file")
    keep = [i for i, x in enumerate(f) if band[0] <= x <= band[1]]
    fb = [f[i] for i in keep]
    fig, ax = figure(1200, 900, 3, 1, sharex=True)
    for e in frf["diag"]:
        line, = ax[0][0].semilogy(fb, [e["accel_ratio"][i] for i in keep], lw=0.9,
                                  label=e["channel"])
        phase = np.degrees(np.unwrap(np.radians([e["phase_deg"][i] for i in keep])))
        ax[1][0].plot(fb, phase, lw=0.9, color=line.get_color())
        ax[2][0].plot(fb, [e["coherence"][i] for i in keep], lw=0.9, color=line.get_color())
    ax[0][0].set(ylabel="|a_table / a_command|",
                 title=f"FRF used ({source}), diagonal as acceleration per commanded "
                       f"acceleration, over its identified band {band[0]:g}-{band[1]:g} Hz")
    ax[1][0].set(ylabel="phase, degrees (unwrapped)")
    ax[2][0].set(ylabel="multiple coherence", ylim=(0, 1.05), xlabel="frequency, Hz",
                 xlim=(band[0], band[1]))
    for a in (ax[0][0], ax[1][0], ax[2][0]):
        a.grid(True, which="both", alpha=0.3)
    ax[0][0].legend(fontsize=8, ncol=3)
    fig.tight_layout()
    save(fig, out_dir, "frf.png", written)


def model_error_plot(d, out_dir, written):
    m = d.get("model_error")
    if not m or not m["f_hz"]:
        return  # no line of the band carries drive
    fig, ax = figure(1200, 600, 2, 1, sharex=True)
    ax[0][0].plot(m["f_hz"], m["gain"], lw=0.8, label="|g|")
    ax[0][0].plot(m["f_hz"], m["radius"], lw=0.8, color="tab:red",
                  label=f"Eq. 13 radius |1 - alpha g|, alpha = {m['alpha']:g}")
    ax[0][0].axhline(1.0, color="0.3", lw=0.8, ls="--")
    ax[0][0].set(ylabel="gain, radius",
                 title=f"model error g that run k = {m['run']} measures against the FRF used "
                       f"(1: the FRF is right; radius above 1: a fixed gain diverges there)")
    ax[0][0].legend(fontsize=8)
    ax[1][0].plot(m["f_hz"], m["phase_deg"], lw=0.8)
    ax[1][0].axhline(90, color="0.3", lw=0.8, ls="--")
    ax[1][0].axhline(-90, color="0.3", lw=0.8, ls="--")
    ax[1][0].set(xlabel="frequency, Hz", ylabel="arg g, degrees", ylim=(-180, 180))
    for a in ax[0]:
        a.grid(True, alpha=0.3)
    ax[1][0].grid(True, alpha=0.3)
    fig.tight_layout()
    save(fig, out_dir, "model_error.png", written)


def response_spectra(d, out_dir, written):
    chans = d["channels"]
    rows = math.ceil(len(chans) / 2)
    fig, ax = figure(1200, 400 * rows, rows, 2)
    periods = d["periods_s"]
    for i, ch in enumerate(chans):
        a = ax[i // 2][i % 2]
        target = ch["psa_target_g"]
        a.fill_between(periods, [0.9 * v for v in target], [1.1 * v for v in target],
                       color="0.85", label="target +-10 %")
        a.loglog(periods, target, lw=1.0, label="target")
        a.loglog(periods, ch["psa_achieved_g"], lw=1.0, label="achieved")
        a.set(title=f"{ch['name']}: {100 * d['damping']:.0f} %-damped PSA",
              xlabel="period, s", ylabel=f"PSA, {unit(ch)}")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    for j in range(len(chans), rows * 2):
        ax[j // 2][j % 2].axis("off")
    fig.tight_layout()
    save(fig, out_dir, "response_spectra.png", written)


def probe_plot(d, out_dir, written):
    s = d["summary"]
    if s.get("method") == "secant":
        return  # its step has no alpha_k (the model error per band is fitted instead)
    its = [e for e in s["iterations"] if "probe" in e]
    fig, ax = figure(1200, 450, 1, 3)
    if its:
        ks = [e["k"] for e in its]
        # alpha_k is the gain of the step that made D_k: D0 = J0 R had none.
        stepped = [(e["k"], complex(*e["probe"]["alpha"])) for e in its if e["k"] > 0]
        ax[0][0].plot([k for k, _ in stepped], [abs(a) for _, a in stepped], "o-")
        ax[0][1].plot([k for k, _ in stepped],
                      [math.degrees(math.atan2(a.imag, a.real)) for _, a in stepped], "o-")
        for c, ch in enumerate(d["channels"]):
            diag = [complex(*e["probe"]["impedance_diag"][c]) for e in its
                    if c < len(e["probe"]["impedance_diag"])]
            if len(diag) == len(ks):
                ax[0][2].semilogy(ks, [abs(z) for z in diag], "o-", label=ch["name"])
        ax[0][2].legend(fontsize=8)
    else:
        ax[0][1].text(0.5, 0.5, "summary.json keeps no probe line", ha="center")
    f = s.get("probe_hz", 0)
    ax[0][0].set(xlabel="iteration k", ylabel="|alpha_k|", title=f"complex gain at {f:.3f} Hz")
    ax[0][1].set(xlabel="iteration k", ylabel="arg alpha_k, degrees", title="its phase")
    ax[0][2].set(xlabel="iteration k", ylabel="|J_ii|, m/g", title="impedance diagonal")
    for a in ax[0]:
        a.grid(True, alpha=0.3)
        if its:
            a.set_xticks([e["k"] for e in its])
    fig.tight_layout()
    save(fig, out_dir, "probe_line.png", written)


CAPTIONS = {
    "rmse_iterations.png": "Relative and absolute RMSE of each channel in the control band, per "
                           "control iteration (k = 0 is the response to D0 = J0 R).",
    "rmse_table_runs.png": "Relative RMSE against the table runs spent (learning runs counted, "
                           "identification not): what a campaign costs the specimen.",
    "error_spectra.png": "Error spectra of the last iteration against the reference's (dotted), "
                         "Welch; grey: the control band the iteration corrects.",
    "frf.png": "The FRF the campaign iterated with, its diagonal as table acceleration per "
               "commanded acceleration (the double integrator's rise taken off), unwrapped "
               "phase and multiple coherence, over its identified band.",
    "model_error.png": "The model error g per line of the control band: the last control run's "
                       "response against what the FRF used predicts of its drive (1: the FRF "
                       "is right), and Eq. 13's "
                       "radius |1 - alpha g| of a fixed real gain: above 1 (beyond 90 degrees "
                       "of phase error), the traditional iteration diverges at that line.",
    "response_spectra.png": "5 %-damped pseudo-acceleration spectra of the reference and of the "
                            "last response, with the +-10 % band of the usual acceptance check.",
    "probe_line.png": "The complex gain alpha_k and the impedance diagonal at the probe line, "
                      "per iteration (the paper's Figs. 15-17).",
}


def caption(name):
    if name.startswith("time_"):
        ch = name[len("time_"):-len(".png")]
        return (f"{ch}: reference (thin, dark) over achieved (broad, orange), min/max envelopes over the "
                f"whole record and over its strong motion (Arias 5-95 %, shaded on the left); "
                f"below, the error in the control band, the one the RMSE table counts.")
    return CAPTIONS.get(name, name)


def items(title, lines):
    if not lines:
        return f"<h2>{html.escape(title)}</h2><p>none</p>"
    return (f"<h2>{html.escape(title)}</h2><ul>" +
            "".join(f"<li>{html.escape(str(w))}</li>" for w in lines) + "</ul>")


def last_run_table(d):
    s = d["summary"]
    last = s["iterations"][-1]
    rows = [("band-limited relative RMSE, %", last.get("rmse_rel")),
            ("broadband relative RMSE, %", last.get("rmse_rel_broadband")),
            ("peak against the reference's, %", last.get("peak_err_rel")),
            ("PSA (5 %) periods outside +-10 %, %", last.get("psa_share_outside_10pct"))]
    floor = s.get("noise_floor")
    if isinstance(floor, list) and floor:
        rows.append(("noise floor (noise / reference RMS), %",
                     [c.get("floor_rel") for c in floor]))
    out = ["<table><tr><th></th>" +
           "".join(f"<th>{html.escape(c['name'])}</th>" for c in d["channels"]) + "</tr>"]
    for label, values in rows:
        if not isinstance(values, list):
            continue
        cells = "".join(f"<td>{100 * v:+.1f}</td>" if isinstance(v, (int, float)) else
                        "<td>quiet</td>" for v in values)
        out.append(f"<tr><th>{html.escape(label)}</th>{cells}</tr>")
    return "".join(out) + "</table>"


def page(d, out_dir, written):
    s = d["summary"]
    names = [c["name"] for c in d["channels"]]
    rows = []
    for e in s["iterations"]:
        cells = []
        for c, ch in enumerate(d["channels"]):
            if quiet(ch):
                cells.append(f"{e['rmse_abs_g'][c]:.4f} g")
            else:
                cells.append(f"{100 * e['rmse_rel'][c]:.1f} % ({e['rmse_abs_g'][c]:.4f} g)")
        rows.append(f"<tr><td>{e['k']}</td><td>{e['table_runs']}</td>" +
                    "".join(f"<td>{x}</td>" for x in cells) + "</tr>")
    runs_to = s.get("table_runs_to", {})
    reach = ", ".join(f"{t}: {runs_to.get(t) if runs_to.get(t) is not None else 'not reached'}"
                      for t in ("10%", "5%", "3%"))
    prov = s.get("provenance") or {}
    soft = prov.get("software", {})
    images = []
    for name in written:
        with open(os.path.join(out_dir, name), "rb") as f:
            data = base64.b64encode(f.read()).decode("ascii")
        images.append(f'<figure><img alt="{name}" src="data:image/png;base64,{data}">'
                      f"<figcaption><b>{html.escape(name)}</b>: "
                      f"{html.escape(caption(name))}</figcaption></figure>")
    reason = f" ({html.escape(s['reason'])})" if s.get("reason") else ""
    ref_source = (prov.get("reference") or {}).get("source", s.get("reference", {}).get("source", ""))
    text = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Campaign {html.escape(d['folder'])}</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1250px}}
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}
img{{max-width:100%}}figure{{margin:1em 0}}figcaption{{color:#333;font-size:90%}}</style>
</head><body>
<h1>Campaign report</h1>
<p>{html.escape(d['folder'])}: method {html.escape(s['method'])}, FRF
{html.escape(s['frf'].get('source', ''))} {html.escape(s['frf'].get('path', ''))},
result <b>{html.escape(s.get('result', ''))}</b>{reason}; {len(s['iterations'])} control runs,
reference {html.escape(str(ref_source))}.</p>
<p id="provenance">Started {html.escape(str(prov.get('started_utc', 'unknown')))} on
{html.escape(str(prov.get('host', 'unknown')))} by {html.escape(str(prov.get('user', 'unknown')))};
rig {html.escape(str(prov.get('rig', 'unknown')))}; {html.escape(str(soft.get('name', 'shaketable')))}
{html.escape(str(soft.get('version', 'unknown')))} (git {html.escape(str(soft.get('git_revision', 'unknown')))}).</p>
<p id="runs-to">Table runs to reach a worst channel of 10 / 5 / 3 %: {html.escape(reach)}.</p>
<h2>RMSE per channel (control band)</h2>
<p>Relative to the reference RMS, with the absolute error; a quiet channel (zero reference)
shows its absolute error only.</p>
<table><tr><th>k</th><th>table runs</th>{''.join(f'<th>{html.escape(n)}</th>' for n in names)}</tr>
{''.join(rows)}</table>
<h2>The last run beyond the control band</h2>
{last_run_table(d)}
{items("Identification: coherence warnings of the FRF used", s.get("identification_warnings", []))}
{items("Reference warnings (conditioning, noise floor)", s.get("reference_warnings", []))}
<h2>Plots</h2>
{''.join(images)}
<script>
// How many figures the browser decoded, on the body (data-figures="12 of 12"): what the
// browser test reads. Inline, like everything on the page: it opens with no network.
window.addEventListener("load", function () {{
  var images = document.images, decoded = 0;
  for (var i = 0; i < images.length; i++) {{
    if (images[i].complete && images[i].naturalWidth > 0) decoded++;
  }}
  document.body.setAttribute("data-figures", decoded + " of " + images.length);
}});
</script>
</body></html>
"""
    path = os.path.join(out_dir, "index.html")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    print(path)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: campaign_report.py DATA.json OUT_DIR")
    with open(sys.argv[1], encoding="utf-8") as f:
        d = json.load(f)
    out_dir = sys.argv[2]
    written = []
    rmse_plots(d, out_dir, written)
    time_plots(d, out_dir, written)
    error_spectra(d, out_dir, written)
    frf_plot(d, out_dir, written)
    model_error_plot(d, out_dir, written)
    response_spectra(d, out_dir, written)
    probe_plot(d, out_dir, written)
    page(d, out_dir, written)


if __name__ == "__main__":
    main()
