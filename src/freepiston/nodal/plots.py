"""Plots of a nodal result: displacements, pressures, temperatures against time; p-V loops;
the run's history cycle by cycle."""

from __future__ import annotations

from pathlib import Path


def _figure(rows: int = 1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(rows, 1, figsize=(8, 3.2 * rows), sharex=True, squeeze=False)
    return plt, fig, axes[:, 0]


def _series_plot(path: Path, time, columns: dict, keys: list[str], scale: float, ylabel: str,
                 title: str) -> Path:
    plt, fig, (ax,) = _figure()
    for key in keys:
        ax.plot(time, columns[key] * scale, label=key)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _pv_plot(path: Path, columns: dict, spaces: list[tuple[str, str, str]]) -> Path:
    plt, fig, axes = _figure(len(spaces))
    for ax, (label, vkey, pkey) in zip(axes, spaces, strict=True):
        ax.plot(columns[vkey] * 1e6, columns[pkey] * 1e-6)
        ax.set_xlabel("volume (cm^3)")
        ax.set_ylabel("pressure (MPa)")
        ax.set_title(f"p-V diagram: {label}")
        ax.grid(alpha=0.3)
        ax.tick_params(labelbottom=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _history_plot(path: Path, result) -> Path:
    """Amplitudes, indicated power and matrix temperatures per cycle; dashed lines mark
    the cycles after which the matrix temperatures were extrapolated."""
    import numpy as np

    index = [c.index for c in result.cycles]
    matrix = np.array([c.matrix_temperatures_k for c in result.cycles])
    plt, fig, axes = _figure(3)
    axes[0].plot(index, [1e3 * c.piston_amplitude_m for c in result.cycles], label="piston")
    axes[0].plot(index, [1e3 * c.displacer_amplitude_m for c in result.cycles],
                 label="displacer")
    axes[0].set_ylabel("amplitude (mm)")
    axes[0].set_title(f"{result.engine}: {result.status} after {len(index)} cycles")
    axes[1].plot(index, [c.power_indicated_w for c in result.cycles], label="indicated")
    axes[1].plot(index, [c.power_useful_w for c in result.cycles], label="useful")
    axes[1].set_ylabel("power (W)")
    for k in range(matrix.shape[1] if matrix.ndim == 2 else 0):
        axes[2].plot(index, matrix[:, k], label=f"matrix {k}")
    axes[2].set_ylabel("temperature (K)")
    axes[2].set_xlabel("cycle")
    for ax in axes:
        for n, cycle in enumerate(result.extrapolated_cycles):
            ax.axvline(cycle, color="0.5", ls="--", lw=0.8,
                       label="extrapolated" if n == 0 else None)
        ax.grid(alpha=0.3)
        if ax.lines:
            ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_result(result, directory: Path) -> list[Path]:
    """Write displacements.png, pressures.png, temperatures.png, pv.png and cycles.png (the
    run's history); return the paths."""
    s = result.series
    cols, t = s.columns, s.time
    out = [
        _series_plot(directory / "displacements.png", t, cols, ["y_p_m", "y_d_m", "x_c_m"], 1e3,
                     "displacement (mm)", f"{result.engine}: piston, displacer (relative), casing"),
        _series_plot(directory / "pressures.png", t, cols,
                     [k for k in cols if k.startswith("pressure_")], 1e-6, "pressure (MPa)",
                     "cell, gas-spring and bounce pressures"),
        _series_plot(directory / "temperatures.png", t, cols,
                     [k for k in cols if k.startswith(("temperature_", "matrix_temperature"))],
                     1.0, "temperature (K)", "gas and matrix temperatures"),
    ]
    spaces = [("expansion space", "volume_expansion_m3", "pressure_expansion_pa"),
              ("compression space", "volume_compression_m3", "pressure_compression_pa")]
    out.append(_pv_plot(directory / "pv.png", cols, spaces))
    if result.cycles:
        out.append(_history_plot(directory / "cycles.png", result))
    return out
