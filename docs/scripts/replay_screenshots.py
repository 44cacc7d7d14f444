"""Regenerate the pictures of docs/replay.md: real screenshots of the rerun viewer.

    python docs/scripts/replay_screenshots.py docs/img [--log run.mcap]

Runs the default config (or takes ``--log``) and ``examples/mesh-silhouette.yaml``,
replays them with ``fcgrasp replay --save``, opens each .rrd in a headless rerun viewer
(the one shipped in rerun-sdk, ``rr.Viewer.spawn(headless=True)``: software Vulkan, no
display needed: ``apt-get install mesa-vulkan-drivers``), puts its cursor on rank 1,
paused, as ``fcgrasp replay --spawn`` does, and saves the viewer's own screenshots:

    replay-all.png      the whole layout
    replay-object.png   the object view           (the view's own screenshot)
    replay-wrench.png   the wrench-space view
    replay-plots.png    the plots column: score by rank, histogram, timings, stacked
    replay-mesh.png     the mesh view of the mesh-silhouette run
    replay-mcap.png     `rerun run.mcap`: rerun's own MCAP importer on the log, at its end
    plot-default.png    `fcgrasp run --plot`: the matplotlib picture of the run
"""

from __future__ import annotations

import argparse
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from PIL import Image

BIN = Path(sys.executable).parent
ROOT = Path(__file__).resolve().parents[2]


def viewer_binary() -> str:
    import rerun_cli  # the native viewer binary ships in rerun-sdk's rerun_cli package

    return str(Path(rerun_cli.__file__).with_name("rerun"))


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def fcgrasp(*args: str) -> None:
    subprocess.run([str(BIN / "fcgrasp"), *args], check=True, stdout=subprocess.DEVNULL)


def loaded(viewer, wait: float = 60.0) -> str:
    """The store id of the recording the viewer opened, once it has loaded."""
    deadline = time.monotonic() + wait
    while time.monotonic() < deadline:
        state = viewer.get_state()
        if state.recordings and not state.loading:
            return state.recordings[0].store_id
        time.sleep(0.2)
    sys.exit("replay_screenshots: the viewer did not load the recording")


def shots(
    source: Path, views: dict[str, Path], whole: Path | None = None, settle: float = 3.0
) -> None:
    """Open ``source`` in a headless viewer of its own; with a ``rank`` timeline pause on
    rank 1, else follow to the end; then the whole window to ``whole`` and each view whose
    name starts with a key of ``views`` to its path."""
    import rerun as rr

    viewer = rr.Viewer.spawn(
        headless=True, port=free_port(), executable_path=viewer_binary(), hide_welcome_screen=True
    )
    try:
        _shots(viewer, source, views, whole, settle)
    finally:
        viewer.quit()


def _shots(viewer, source: Path, views: dict[str, Path], whole: Path | None, settle: float) -> None:
    viewer.open(str(source))
    store = loaded(viewer)
    (rec,) = [r for r in viewer.get_state().recordings if r.store_id == store]
    if any(t.name == "rank" for t in rec.timelines):
        viewer.set_time("rank", sequence=1, play_state="paused", recording=store)
    else:
        viewer.set_time(play_state="following", recording=store)
    time.sleep(settle)  # let the software renderer settle, the loading notices fade
    if whole is not None:
        viewer.save_screenshot(str(whole))
    for view in viewer.get_state().views:
        for prefix, out in views.items():
            if view.name.startswith(prefix):
                viewer.save_screenshot(str(out), view_id=view.view_id)


def stack(parts: list[Path], out: Path) -> None:
    images = [Image.open(p) for p in parts]
    width = max(i.width for i in images)
    canvas = Image.new("RGB", (width, sum(i.height for i in images)), (13, 16, 17))
    y = 0
    for img in images:
        canvas.paste(img, (0, y))
        y += img.height
    canvas.save(out, optimize=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out", type=Path, help="folder for the pictures (docs/img)")
    ap.add_argument("--log", type=Path, help="a run log to show (default: run the default)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="replay-shots-"))
    try:
        log = args.log
        if log is None:
            log = work / "default.mcap"
            fcgrasp(
                "run",
                "--quiet",
                "--out",
                str(log),
                "--force",
                "--plot",
                str(args.out / "plot-default.png"),
            )
        mesh = work / "mesh-silhouette.mcap"
        fcgrasp(
            "run", str(ROOT / "examples" / "mesh-silhouette.yaml"), "--quiet", "--out", str(mesh)
        )
        for run in (log, mesh):
            fcgrasp("replay", str(run), "--save", str(work / f"{run.stem}.rrd"))
        names = ("Score by rank", "Score histogram", "Stage timings")
        plots = {name: work / f"plot-{k}.png" for k, name in enumerate(names)}
        views = {
            "Object, contacts": args.out / "replay-object.png",
            "Wrench space": args.out / "replay-wrench.png",
        }
        shots(work / f"{log.stem}.rrd", {**views, **plots}, args.out / "replay-all.png")
        stack(list(plots.values()), args.out / "replay-plots.png")
        shots(work / "mesh-silhouette.rrd", {"Mesh ": args.out / "replay-mesh.png"})
        shots(log, {}, args.out / "replay-mcap.png", settle=12.0)
        for png in args.out.glob("replay-*.png"):
            with Image.open(png) as img:
                img.save(png, optimize=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"wrote the pictures of docs/replay.md to {args.out}")


if __name__ == "__main__":
    main()
