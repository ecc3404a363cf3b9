"""The validation report: every case of ``wectool.validation.cases`` as a Markdown section
with its checks, a table and a figure (PNG beside the page).

    python -m wectool.validation [--out docs] [--quick] [--only KEY ...]

writes ``<out>/validation.md`` and ``<out>/validation/<case>.png``.
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

from wectool.domain.atomicio import atomic_path
from wectool.validation.cases import CASES, Comparison


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    x = float(x)
    if x == 0 or 1e-3 <= abs(x) < 1e5:
        return f"{x:.4g}"
    return f"{x:.3e}"


def figure(c: Comparison, path: Path) -> None:
    """The case's panels side by side."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(c.panels), figsize=(6.4 * len(c.panels), 4.2), squeeze=False)
    for ax, panel in zip(axes[0], c.panels):
        for curve in panel.curves:
            if curve.kind == "points":
                ax.plot(curve.x, curve.y, "o", ms=4, mfc="none", label=curve.label)
            else:
                ax.plot(curve.x, curve.y, "-", lw=1.4, label=curve.label)
        ax.set_xlabel(panel.xlabel)
        ax.set_ylabel(panel.ylabel)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(c.title)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def section(c: Comparison, seconds: float, png: str | None) -> str:
    ok = "passes" if not c.failures() else "FAILS"
    lines = [f"## {c.title}", "", f"- **Model:** {c.model}", f"- **Reference:** {c.reference}",
             f"- **Verdict:** {ok} ({len(c.checks)} checks; {seconds:.1f} s to compute)", "",
             "| check | value | limit | |", "|---|---|---|---|"]
    lines += [f"| {k.quantity} | {_fmt(k.value)} | {k.relation} {_fmt(k.limit)} | {'ok' if k.passed else 'FAIL'} |"
              for k in c.checks]
    header, rows = c.table
    lines += ["", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in rows]
    if png:
        lines += ["", f"![{c.title}]({png})"]
    return "\n".join(lines) + "\n"


def write(out: Path, quick: bool = False, only=()) -> list[Comparison]:
    """Run the cases (``quick``: not the slow ones; ``only``: these keys or function names) and
    write the report under ``out``; returns the comparisons."""
    out = Path(out)
    (out / "validation").mkdir(parents=True, exist_ok=True)
    done, parts = [], []
    for func, kwargs, slow in CASES:
        if (quick and slow) or (only and func.__name__ not in only):
            continue
        print(f"validation: {func.__name__}({', '.join(f'{k}={v!r}' for k, v in kwargs.items())}) ...", flush=True)
        t0 = time.perf_counter()
        c = func(**kwargs)
        seconds = time.perf_counter() - t0
        png = None
        if c.panels:
            png = f"validation/{c.key}.png"
            figure(c, out / png)
        parts.append(section(c, seconds, png))
        done.append(c)
        print(f"validation: {c.key}: {'ok' if not c.failures() else 'FAILS: ' + '; '.join(c.failures())} "
              f"({seconds:.1f} s)", flush=True)
    head = ["# Validation report", "",
            "Each model of wectool against an independent reference: published data, analytic",
            "solutions, conservation laws. The checks and their limits are the ones the tests assert",
            "(`wectool.validation.cases`; the tests call the same functions). Regenerate this page with",
            "", "    python -m wectool.validation" + (" --quick" if quick else ""), "",
            f"Generated with Python {platform.python_version()}, numpy {np.__version__}, on "
            f"{platform.machine()} ({'quick: slow cases left out' if quick else 'all cases'}).", "",
            "| case | verdict |", "|---|---|"]
    head += [f"| {c.title} | {'passes' if not c.failures() else 'FAILS'} |" for c in done]
    with atomic_path(out / "validation.md") as tmp:
        Path(tmp).write_text("\n".join(head) + "\n\n" + "\n".join(parts))
    return done


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m wectool.validation", description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs", help="folder for validation.md and its figures (default: docs)")
    ap.add_argument("--quick", action="store_true", help="leave out the slow cases (minutes of SPH each)")
    ap.add_argument("--only", nargs="*", default=(), help="run only these case functions")
    args = ap.parse_args(argv)
    done = write(Path(args.out), args.quick, tuple(args.only))
    failed = [c.key for c in done if c.failures()]
    print(f"validation: {len(done) - len(failed)} of {len(done)} cases pass; wrote {Path(args.out) / 'validation.md'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
