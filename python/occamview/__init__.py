"""OccamView from Python: scenes, the RGB-D simulator, episodes, step-wise control and selectors.

Conventions (every function and class): poses are 4x4 float64 camera-to-world matrices T_W_C with
OpenCV camera axes (x right, y down, z forward) in a z-up world, in metres. Arrays handed out are
copies, except the grid states a selector's select() receives (a read-only view, valid during the
call). Bad shapes or dtypes raise ValueError: "what: expected (N,4,4) float64, got (4,4) float32".
See docs/python.md.
"""

from ._occamview import (  # noqa: F401  (the public API)
    Camera,
    Config,
    ConfigError,
    Env,
    Replay,
    Error,
    FormatError,
    IoError,
    NotFoundError,
    Scene,
    Simulator,
    depth_to_millimetres,
    evaluate,
    git_revision,
    load_gaussians,
    load_planning_dump,
    look_at,
    pose_from_tum,
    pose_to_tum,
    proxy_coverage,
    read_png,
    run_episode,
    save_gaussians,
    select_occamview,
    selectors,
)


class ViewSelector:
    """Base class of a view selector written in Python, run inside the C++ episode loop.

    Subclass it and implement select(); pass an instance as run_episode(..., selector=...) or
    Env(..., selector=...). Class attributes:

    name -- recorded as the method in metrics.json and config.json (default: the class name)
    needs_object_memory -- True makes the episode run the configured detector and pass the
        object memory in context["objects"] (otherwise None)
    """

    name = None
    needs_object_memory = False

    def select(self, context, candidates):
        """Choose one candidate of a planning step.

        context: {"grid": {"states": (nx,ny,nz) uint8 read-only view (0 unknown, 1 free,
                  2 free near a surface, 3 occupied), "origin": (3,), "voxel_size", "dims"},
                  "camera": Camera, "objects": list of dicts or None,
                  "T_W_C": (4,4) float64 current pose, "frame": int}
        candidates: {"key": (N,) uint64 pool keys, "T_W_C": (N,4,4) float64,
                     "ig_geo": (N,) float64 the backbone's geometric gain}

        Returns an index into the candidates, (index, {"score name": value}) or a dict
        {"index", "scores", "note", "reason"}; ties should break towards the lower index.
        """
        raise NotImplementedError("ViewSelector.select")


def data_dir():
    """The package's shipped data: protocols/ (the experiment protocols, *.yaml) and viewer/
    (viewer.js, the episode viewer's script that `occamview view` copies), as a pathlib.Path."""
    from pathlib import Path

    return Path(__file__).resolve().parent / "share" / "occamview"


def protocol(name):
    """The path of a shipped protocol by name ("quick", "rooms", ...), as a str."""
    path = data_dir() / "protocols" / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in (data_dir() / "protocols").glob("*.yaml"))
        raise NotFoundError(f"protocol '{name}': no {path} (shipped: {', '.join(known)})")
    return str(path)


__all__ = [name for name in dir() if not name.startswith("_")]
