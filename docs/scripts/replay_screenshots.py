"""Regenerate the pictures of docs/replay.md: real screenshots of the rerun viewer.

    python docs/scripts/replay_screenshots.py docs/img [--log run.mcap]

Runs the default config (or takes ``--log``), replays it with ``fcgrasp replay --save``,
opens the .rrd in the rerun viewer shipped in rerun-sdk under a virtual X display (Xvfb,
software Vulkan: ``apt-get install xvfb mesa-vulkan-drivers``) with the viewer's own
``--screenshot-to``, and writes

    replay-all.png      the whole layout
    replay-object.png   the object view        (cropped from the whole layout)
    replay-wrench.png   the wrench-space view  (cropped)
    replay-plots.png    the plots column       (cropped)
    replay-mcap.png     `rerun run.mcap`: rerun's own MCAP importer on the log
    plot-default.png    `fcgrasp run --plot`: the matplotlib picture of the run

The crops follow the blueprint's column shares (3 : 3 : 2) and the object view's row share
(3 of 5) at the viewer's default panel sizes; check them by eye after a rerun upgrade.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from PIL import Image

WIDTH, HEIGHT = 1800, 1050  # the viewer window; the screenshot is at the display's scale
BIN = Path(sys.executable).parent


def viewer() -> str:
    import rerun_cli  # the native viewer binary ships in rerun-sdk's rerun_cli package

    return str(Path(rerun_cli.__file__).with_name("rerun"))


def screenshot(source: Path, out: Path, display: str) -> None:
    """The viewer's own screenshot of ``source`` (an .rrd or .mcap), once it has loaded."""
    env = {**os.environ, "DISPLAY": display, "WGPU_BACKEND": "vulkan"}
    done = subprocess.run(
        [viewer(), "--window-size", f"{WIDTH}x{HEIGHT}", "--screenshot-to", str(out), str(source)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    if done.returncode != 0 or not out.exists():
        sys.exit(f"replay_screenshots: the viewer failed on {source}:\n{done.stderr[-2000:]}")


def crop(full: Path, box: tuple[float, float, float, float], out: Path) -> None:
    """``box`` (left, top, right, bottom) as fractions of the picture; written at half size
    (the screenshot is at twice the window's size on this display)."""
    with Image.open(full) as img:
        w, h = img.size
        part = img.crop((int(box[0] * w), int(box[1] * h), int(box[2] * w), int(box[3] * h)))
        part = part.resize((part.width // 2, part.height // 2), Image.LANCZOS)
        part.save(out, optimize=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="folder for the pictures (docs/img)")
    ap.add_argument("--log", type=Path, help="a run log to show (default: run the default)")
    ap.add_argument("--display", default=":77", help="X display for Xvfb (default :77)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="replay-shots-"))
    xvfb = subprocess.Popen(
        ["Xvfb", args.display, "-screen", "0", f"{WIDTH}x{HEIGHT}x24"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        time.sleep(2)
        log = args.log
        if log is None:
            log = work / "default.mcap"
            plot = args.out / "plot-default.png"
            subprocess.run(
                [str(BIN / "fcgrasp"), "run", "--quiet", "--out", str(log), "--force"]
                + ["--plot", str(plot)],
                check=True,
            )
        rrd = work / "default.rrd"
        subprocess.run([str(BIN / "fcgrasp"), "replay", str(log), "--save", str(rrd)], check=True)
        full = work / "full.png"
        screenshot(rrd, full, args.display)
        with Image.open(full) as img:
            img.resize((img.width // 2, img.height // 2), Image.LANCZOS).save(
                args.out / "replay-all.png", optimize=True
            )
        # the viewport: under the top bar and above the time panel (fractions of the
        # window measured on the screenshot); the object view is the top of column 1
        top, bottom, split = 0.036, 0.762, 0.470
        crop(full, (0.0, top, 3 / 8, split), args.out / "replay-object.png")
        crop(full, (3 / 8, top, 6 / 8, bottom), args.out / "replay-wrench.png")
        crop(full, (6 / 8, top, 1.0, bottom), args.out / "replay-plots.png")
        mcap = work / "mcap.png"
        screenshot(log, mcap, args.display)
        with Image.open(mcap) as img:
            img.resize((img.width // 2, img.height // 2), Image.LANCZOS).save(
                args.out / "replay-mcap.png", optimize=True
            )
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=10)
        shutil.rmtree(work, ignore_errors=True)
    print(f"wrote the pictures of docs/replay.md to {args.out}")


if __name__ == "__main__":
    main()
