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
    ax[0][0].set(xlabel="iteration k", ylabel="RMSE, g", title="absolute RMSE (control band)")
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


def time_plots(d, out_dir, written):
    fs = d["fs_hz"]
    for ch in d["channels"]:
        n = len(ch["reference_g"])
        t = [i / fs for i in range(n)]
        fig, ax = figure(1200, 600, 2, 1, sharex=True)
        ax[0][0].plot(t, ch["reference_g"], lw=0.8, label="reference")
        ax[0][0].plot(t, ch["response_g"], lw=0.8, alpha=0.8, label="achieved")
        ax[0][0].set(ylabel="acceleration, g",
                     title=f"{ch['name']}: reference and achieved, iteration {d['last_k']}")
        ax[0][0].legend(fontsize=8)
        ax[1][0].plot(t, ch["error_g"], lw=0.8, color="tab:red")
        ax[1][0].set(xlabel="time, s", ylabel="error, g", title="error (reference - achieved)")
        for a in (ax[0][0], ax[1][0]):
            a.grid(True, alpha=0.3)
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
                 ylabel="PSD, g^2/Hz",
                 title=f"error spectra, iteration {d['last_k']} (dotted: reference; "
                       f"grey: control band; Welch, {d['psd_segment']} samples)")
    ax[0][0].grid(True, which="both", alpha=0.3)
    ax[0][0].legend(fontsize=8, ncol=2)
    fig.tight_layout()
    save(fig, out_dir, "error_spectra.png", written)


def frf_plot(d, out_dir, written):
    frf = d["frf"]
    f = frf["f_hz"]
    source = d["summary"]["frf"].get("source", "file")
    fig, ax = figure(1200, 900, 3, 1, sharex=True)
    for e in frf["diag"]:
        line, = ax[0][0].semilogy(f, e["magnitude"], lw=0.9, label=e["channel"])
        ax[1][0].plot(f, e["phase_deg"], lw=0.9, color=line.get_color())
        ax[2][0].plot(f, e["coherence"], lw=0.9, color=line.get_color())
    lo, hi = d["summary"].get("metrics_band_hz", [0.1, 20])
    ax[0][0].set(ylabel="|H_ii|, g/m",
                 title=f"FRF used ({source}): diagonal, with the multiple coherence")
    ax[1][0].set(ylabel="phase, degrees", ylim=(-180, 180))
    ax[2][0].set(ylabel="coherence", ylim=(0, 1.05), xlabel="frequency, Hz",
                 xlim=(0, min(f[-1], 1.5 * hi)))
    for a in (ax[0][0], ax[1][0], ax[2][0]):
        a.grid(True, alpha=0.3)
        a.axvspan(lo, hi, color="0.93", zorder=0)
    ax[0][0].legend(fontsize=8, ncol=3)
    fig.tight_layout()
    save(fig, out_dir, "frf.png", written)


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
              xlabel="period, s", ylabel="PSA, g")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    for j in range(len(chans), rows * 2):
        ax[j // 2][j % 2].axis("off")
    fig.tight_layout()
    save(fig, out_dir, "response_spectra.png", written)


def probe_plot(d, out_dir, written):
    s = d["summary"]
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
    warnings = s.get("identification_warnings", [])
    warn_html = ("<ul>" + "".join(f"<li>{html.escape(w)}</li>" for w in warnings) + "</ul>"
                 if warnings else "<p>none</p>")
    images = []
    for name in written:
        with open(os.path.join(out_dir, name), "rb") as f:
            data = base64.b64encode(f.read()).decode("ascii")
        images.append(f'<figure><img alt="{name}" src="data:image/png;base64,{data}">'
                      f"<figcaption>{name}</figcaption></figure>")
    reason = f" ({html.escape(s['reason'])})" if s.get("reason") else ""
    text = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Campaign {html.escape(d['folder'])}</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1250px}}
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}
img{{max-width:100%}}figure{{margin:1em 0}}</style></head><body>
<h1>Campaign report</h1>
<p>{html.escape(d['folder'])}: method {html.escape(s['method'])}, FRF
{html.escape(s['frf'].get('source', ''))} {html.escape(s['frf'].get('path', ''))},
result <b>{html.escape(s.get('result', ''))}</b>{reason}; {len(s['iterations'])} control runs,
reference {html.escape(str(s.get('reference', {}).get('source', '')))}.</p>
<h2>RMSE per channel (control band)</h2>
<p>Relative to the reference RMS, with the absolute error; a quiet channel (zero reference)
shows its absolute error only.</p>
<table><tr><th>k</th><th>table runs</th>{''.join(f'<th>{html.escape(n)}</th>' for n in names)}</tr>
{''.join(rows)}</table>
<h2>Identification: coherence warnings</h2>{warn_html}
<h2>Plots</h2>
{''.join(images)}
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
    response_spectra(d, out_dir, written)
    probe_plot(d, out_dir, written)
    page(d, out_dir, written)


if __name__ == "__main__":
    main()
